#!/usr/bin/env bash
# The peer benchmark (issue #17): exports the fine registration's pairs of a dataset (every
# lateral view of S1-S3: its rPC, the frontal half it faces, the initial guess after the coarse
# stage, the true motion) and runs on those exact pairs, alternated repeat by repeat, the core's
# methods and PCL's M1-M5 (`torsobench bench-pairs`) and Open3D 0.16's point-to-point,
# point-to-plane and GICP (scripts/bench_open3d.py, Debian's python3-open3d). Prints per method
# the errors, the views within 2 deg / 10 mm, the time (min and median of the repeats, median over
# pairs), the kNN lower bound, and the time ratios that issue #17 asks about.
#
# DATASET (default: runs/default/dataset, generated as scripts/run.sh does: thesis7, seed 1),
# OUT_DIR (default runs/bench-peers), REPEATS (default 3), THREADS (OpenMP threads of every
# method and of Open3D; default 1), METHODS (torsobench's, space-separated) choose what runs.
# A quiet machine matters: the numbers are only compared within one run.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
out="${OUT_DIR:-$root/runs/bench-peers}"
repeats="${REPEATS:-3}"
threads="${THREADS:-1}"
methods="${METHODS:-M1 M2 M3 M4 M5 P2P P2L P2L_TUKEY SYM_CORE GICP P2L_PROJ SYM_PROJ P2L_PROJ_TUKEY}"
tb="$build_dir/apps/torsobench"
py=/usr/bin/python3 # Debian's, which has python3-open3d (not a pyenv or venv one)

"$root/scripts/install-deps.sh"
"$root/scripts/install-deps.sh" python3-open3d
"$root/scripts/build.sh" torsobench

dataset="${DATASET:-}"
if [ -z "$dataset" ]; then
  dataset="$root/runs/default/dataset"
  # shellcheck source=lib/dataset.sh
  source "$root/scripts/lib/dataset.sh"
  ensure_dataset "$tb" thesis7 "$dataset"
fi

rm -rf "$out/pairs" "$out"/*.csv
mkdir -p "$out"
"$tb" export-pairs --dataset "$dataset" --scenario S1 --scenario S2 --scenario S3 --out "$out/pairs"

method_args=()
for m in $methods; do method_args+=(--method "$m"); done
for ((r = 0; r < repeats; r++)); do
  # The two programs alternate, so that a slow minute of the host falls on both.
  "$tb" bench-pairs --pairs "$out/pairs" "${method_args[@]}" --repeats 1 --first-repeat "$r" \
    --threads "$threads" --out "$out/torsobench_$r.csv"
  OMP_NUM_THREADS="$threads" "$py" "$root/scripts/bench_open3d.py" --pairs "$out/pairs" \
    --repeat "$r" --out "$out/open3d_$r.csv"
done

ratios=()
have() { [[ " $methods " == *" $1 "* ]]; }
for pair in M3/P2L_TUKEY M3/P2L O3D_P2L/P2L O3D_P2L_S8/P2L_TUKEY O3D_GICP/GICP M4/GICP \
  'O3D_*/SYM_PROJ' 'O3D_*/P2L_PROJ' 'O3D_*/P2L_PROJ_TUKEY'; do
  a=${pair%/*} b=${pair#*/}
  { [[ $a == O3D_* ]] || have "$a"; } && have "$b" && ratios+=(--ratio "$pair")
done
"$py" "$root/scripts/bench_summary.py" "$out"/torsobench_*.csv "$out"/open3d_*.csv \
  "${ratios[@]}" | tee "$out/summary.txt"
echo "bench-peers: per-run rows in $out/*.csv, the summary in $out/summary.txt"
