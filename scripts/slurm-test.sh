#!/usr/bin/env bash
# The sharded sweep on a real Slurm (docs/cluster.md): starts a throwaway single-node cluster
# (scripts/slurm-local.sh), runs the ci sweep as 4 shards through scripts/slurm-sweep.sh, kills
# one shard with SIGKILL once it has written a row, resumes the run with --resume, and compares
# the merged run with the single-machine ci run: every non-timing value must be equal, and
# `check` must pass on it. The cluster is stopped by pid at the end, also on failure.
#
#   scripts/slurm-test.sh DATASET SINGLE_RUN   (.ci/run passes build/ci-dataset and
#                                               build/runs/ci)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
tb="$build_dir/apps/torsobench"
dataset="${1:?usage: $0 DATASET SINGLE_RUN}"
single="${2:?usage: $0 DATASET SINGLE_RUN}"
cluster="$(mktemp -d /tmp/torsobench-slurm.XXXXXX)"
out="$build_dir/runs/ci-slurm"

die() { echo "slurm-test: $*" >&2; exit 1; }
trap '"$root/scripts/slurm-local.sh" stop "$cluster"' EXIT
"$root/scripts/slurm-local.sh" start "$cluster"
# shellcheck source=/dev/null
. "$cluster/env"

t0=$(date +%s.%N)
"$root/scripts/slurm-sweep.sh" "$dataset" ci "$out" --shards 4 --fresh --no-models --torsobench "$tb"
read -r array_id merge_id <"$out/slurm/jobs"
# Shard 1 is killed (SIGKILL: no chance to finish its row) once it has finished one cell.
victim="$out/shards/1/results.csv"
rows() { if [ -f "$1" ]; then echo $(($(wc -l <"$1") - 1)); else echo 0; fi; }
for _ in $(seq 600); do
  [ "$(rows "$victim")" -ge 1 ] && break
  [ -z "$(squeue --noheader --jobs "${array_id}_1" 2>/dev/null)" ] && break  # it ended (failed?)
  sleep 0.5
done
[ "$(rows "$victim")" -ge 1 ] || die "shard 1 wrote no row (see $out/slurm/shard-1.out)"
scancel --signal=KILL "${array_id}_1"
killed_rows="$(rows "$victim")"
echo "slurm-test: killed shard 1 after $killed_rows row(s)"
# The merge job can never run now. Once the other shards have ended, --resume resubmits
# shard 1 alone (the others left their .done) and the merge.
for _ in $(seq 1200); do
  [ -z "$(squeue --noheader --jobs "$array_id")" ] && break
  sleep 0.5
done
"$root/scripts/slurm-sweep.sh" "$dataset" ci "$out" --shards 4 --resume --no-models \
  --torsobench "$tb" --wait
t1=$(date +%s.%N)
[ -f "$out/shards/1/.done" ] || die "shard 1 has no .done after --resume"

# Every non-timing value equal to the single-machine run's, no cell lost or twice.
python3 - "$single/results.csv" "$out/results.csv" <<'EOF'
import csv, sys
def rows(path):
    with open(path, newline="") as f:
        r = list(csv.DictReader(f))
    keys = [(x["patient"], x["scenario"], x["method"]) for x in r]
    if len(set(keys)) != len(keys):
        sys.exit(f"slurm-test: {path}: a cell appears twice")
    return dict(zip(keys, r))
a, b = rows(sys.argv[1]), rows(sys.argv[2])
if a.keys() != b.keys():
    sys.exit(f"slurm-test: cells differ: {sorted(a.keys() ^ b.keys())[:5]}")
diff = [(k, c, a[k][c], b[k][c]) for k in a for c in a[k]
        if not c.startswith("time_") and a[k][c] != b[k][c]]
for d in diff[:10]:
    print("slurm-test: differs:", *d, file=sys.stderr)
print(f"slurm-test: {len(a)} cells, {len(diff)} differing non-timing values")
sys.exit(1 if diff else 0)
EOF
"$tb" check --run "$out" --baseline "$root/reports/baselines/ci.yaml"
# The load balance: cells and seconds per shard (the first row's start to the last's end).
for i in 0 1 2 3; do
  cells="$(rows "$out/shards/$i/results.csv")"
  secs=$(awk '/^[0-9T:-]+Z sweep .* finished:/ {print $(NF-1)}' "$out/shards/$i/sweep.log" | tail -1)
  echo "slurm-test: shard $i/4: $cells cells, last sweep ${secs:-?} s"
done
echo "slurm-test: 4 shards on the local Slurm, with the kill and resume: $(awk "BEGIN {printf \"%.0f\", $t1 - $t0}") s wall"
