#!/usr/bin/env bash
# A sweep on a Slurm cluster (docs/cluster.md): an array job of N shards, each
# `torsobench sweep --shard I/N` into OUT/shards/I, and a job that depends on it (afterok) to
# merge them into OUT and write the report.
#
#   scripts/slurm-sweep.sh DATASET SWEEP OUT --shards N [options] [-- SBATCH_OPTION...]
#
#   --shards N        number of shards (array tasks), required
#   --resume          resubmit only the shards that did not finish (no OUT/shards/I/.done); a
#                     shard that had started continues with `sweep --resume`
#   --fresh           start over: remove OUT/shards and OUT's merged run first
#   --cpus N          CPUs per shard (sbatch --cpus-per-task; the shard's --jobs), default 1
#   --no-models       pass --no-models to every shard
#   --wait            wait for the merge job; exit 1 when a shard or the merge failed
#   --torsobench EXE  the executable (default: $TORSOBENCH, else build/apps/torsobench); it and
#                     DATASET must be readable from every node at the same paths
#   --X=V             any other long option in this form goes to both sbatch calls, e.g.
#                     --partition=short --time=01:00:00 --account=lab; so does all after `--`
#
# Prints the two job ids and where the report will be.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

die() { echo "slurm-sweep: $*" >&2; exit 1; }

positional=() sbatch_extra=() shards="" resume=0 fresh=0 cpus=1 models="" wait=0
tb="${TORSOBENCH:-$root/build/apps/torsobench}"
while [ $# -gt 0 ]; do
  case "$1" in
    --shards) [ $# -ge 2 ] || die "--shards needs a number"; shards="$2"; shift 2 ;;
    --shards=*) shards="${1#*=}"; shift ;;
    --cpus) [ $# -ge 2 ] || die "--cpus needs a number"; cpus="$2"; shift 2 ;;
    --cpus=*) cpus="${1#*=}"; shift ;;
    --torsobench) [ $# -ge 2 ] || die "--torsobench needs a path"; tb="$2"; shift 2 ;;
    --torsobench=*) tb="${1#*=}"; shift ;;
    --resume) resume=1; shift ;;
    --fresh) fresh=1; shift ;;
    --no-models) models="--no-models"; shift ;;
    --wait) wait=1; shift ;;
    --) shift; sbatch_extra+=("$@"); break ;;
    --*=*) sbatch_extra+=("$1"); shift ;;
    -*) die "unknown option $1 (sbatch options go as --name=value or after --)" ;;
    *) positional+=("$1"); shift ;;
  esac
done
[ ${#positional[@]} -eq 3 ] || die "usage: $0 DATASET SWEEP OUT --shards N [options] [-- SBATCH_OPTION...]"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "--shards: '$shards' is not a whole number of at least 1"
[[ "$cpus" =~ ^[1-9][0-9]*$ ]] || die "--cpus: '$cpus' is not a whole number of at least 1"
[ "$resume" -eq 1 ] && [ "$fresh" -eq 1 ] && die "--resume and --fresh exclude each other"
command -v sbatch >/dev/null || die "sbatch not found: run on a Slurm login node (or scripts/slurm-local.sh start)"
[ -x "$tb" ] || die "$tb: not an executable (build it, or pass --torsobench)"
tb="$(cd "$(dirname "$tb")" && pwd)/$(basename "$tb")"
dataset="$(cd "${positional[0]}" 2>/dev/null && pwd)" || die "${positional[0]}: no such dataset folder"
sweep="${positional[1]}"
[ -f "$sweep" ] && sweep="$(cd "$(dirname "$sweep")" && pwd)/$(basename "$sweep")"
mkdir -p "${positional[2]}"
out="$(cd "${positional[2]}" && pwd)"

if [ "$fresh" -eq 1 ]; then rm -rf "$out/shards" "$out/results.csv" "$out/slurm"; fi
if [ -d "$out/shards" ] && [ "$resume" -eq 0 ]; then
  die "$out/shards exists: pass --resume to finish that run, or --fresh to start over"
fi
if [ "$resume" -eq 1 ] && [ -f "$out/slurm/shards" ] && [ "$(cat "$out/slurm/shards")" != "$shards" ]; then
  die "--shards $shards: this run was submitted with --shards $(cat "$out/slurm/shards")"
fi
if [ "$resume" -eq 1 ] && [ -f "$out/slurm/jobs" ]; then
  read -r old_array old_merge <"$out/slurm/jobs" || true
  # A shard still queued or running would be run twice; its own job finishes it.
  if [ -n "${old_array:-}" ] && [ -n "$(squeue --noheader --jobs "$old_array" 2>/dev/null)" ]; then
    die "job $old_array still has shards queued or running: wait for them to end (or scancel" \
      "$old_array), then --resume"
  fi
  # The earlier merge job waits on a dependency that can no longer be met.
  [ -n "${old_merge:-}" ] && scancel "$old_merge" 2>/dev/null || true
fi
mkdir -p "$out/shards" "$out/slurm"
echo "$shards" >"$out/slurm/shards"

# The shards still to run: all of them, or with --resume those without their .done marker.
todo=()
for ((i = 0; i < shards; i++)); do
  if [ "$resume" -eq 0 ] || [ ! -f "$out/shards/$i/.done" ]; then todo+=("$i"); fi
done

q() { printf '%q' "$1"; }  # one word, quoted for the job scripts
cat >"$out/slurm/shard.sh" <<EOF
#!/usr/bin/env bash
# One shard of the sweep (written by scripts/slurm-sweep.sh).
set -euo pipefail
i="\${SLURM_ARRAY_TASK_ID:?not an array task}"
run=$(q "$out")/shards/"\$i"
resume=()
[ -f "\$run/results.csv" ] && resume=(--resume)  # a requeued or resubmitted shard continues
$(q "$tb") sweep --dataset $(q "$dataset") --sweep $(q "$sweep") --out "\$run" \\
  --shard "\$i/$shards" --jobs "\${SLURM_CPUS_PER_TASK:-1}" $models "\${resume[@]}"
touch "\$run/.done"
EOF
cat >"$out/slurm/merge.sh" <<EOF
#!/usr/bin/env bash
# The shards merged into one run, and its report (written by scripts/slurm-sweep.sh).
set -euo pipefail
$(q "$tb") merge --from $(q "$out/shards") --out $(q "$out") --fresh
$(q "$tb") report --run $(q "$out")
EOF
chmod +x "$out/slurm/shard.sh" "$out/slurm/merge.sh"

dependency=()
array_id=""
if [ ${#todo[@]} -gt 0 ]; then
  list="$(IFS=,; echo "${todo[*]}")"
  array_id="$(sbatch --parsable --job-name=tb-shard --array="$list" --cpus-per-task="$cpus" \
    --output="$out/slurm/shard-%a.out" "${sbatch_extra[@]}" "$out/slurm/shard.sh")"
  array_id="${array_id%%;*}"
  dependency=(--dependency="afterok:$array_id")
  echo "shards: job $array_id (array $list of 0-$((shards - 1))), logs $out/slurm/shard-<I>.out"
else
  echo "shards: all $shards finished before; merging only"
fi
merge_id="$(sbatch --parsable --job-name=tb-merge "${dependency[@]}" --cpus-per-task=1 \
  --output="$out/slurm/merge.out" "${sbatch_extra[@]}" "$out/slurm/merge.sh")"
merge_id="${merge_id%%;*}"
echo "merge and report: job $merge_id (after the shards), log $out/slurm/merge.out"
echo "report: $out/report.html"
echo "$array_id $merge_id" >"$out/slurm/jobs"

[ "$wait" -eq 1 ] || exit 0
# Wait for the merge job: done, failed, or never to run because a shard failed.
while :; do
  line="$(scontrol show job -o "$merge_id" 2>/dev/null || true)"
  state="$(sed -n 's/.*JobState=\([A-Z_]*\).*/\1/p' <<<"$line")"
  reason="$(sed -n 's/.*Reason=\([^ ]*\).*/\1/p' <<<"$line")"
  case "$state" in
    COMPLETED) echo "slurm-sweep: merged into $out"; exit 0 ;;
    FAILED | CANCELLED | TIMEOUT | NODE_FAIL | OUT_OF_MEMORY | BOOT_FAIL | DEADLINE)
      die "the merge job $merge_id ended $state (see $out/slurm/merge.out)" ;;
    PENDING)
      if [ "$reason" = "DependencyNeverSatisfied" ]; then
        scancel "$merge_id" 2>/dev/null || true
        die "a shard of job $array_id did not finish (see $out/slurm/shard-*.out); the merge job" \
          "was cancelled: run again with --resume"
      fi ;;
    "") die "job $merge_id is no longer known to Slurm: look at $out/slurm/merge.out" ;;
  esac
  sleep 2
done
