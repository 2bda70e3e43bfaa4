#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release), generates the default synthetic
# dataset (preset thesis7, seed 1) and validates it with `torsobench inspect`, writes contact
# sheets of the first patient, the pose curves (thesis figure 4.7) and the segmentation overlays,
# then runs the thesis sweep (every patient x S1-S4 x M1-M5), writes the report beside the
# thesis's numbers and prints the headline table.
#
# OUT_DIR (default runs/default) and PRESET (default thesis7) choose where and what; RESUME=1
# continues a sweep that was stopped instead of starting it again.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
out="${OUT_DIR:-$root/runs/default}"
preset="${PRESET:-thesis7}"
tb="$build_dir/apps/torsobench"

"$root/scripts/build.sh" torsobench  # the tests and benchmarks are test.sh's

dataset="$out/dataset"
# shellcheck source=lib/dataset.sh
source "$root/scripts/lib/dataset.sh"
ensure_dataset "$tb" "$preset" "$dataset"
"$tb" inspect --dataset "$dataset" --no-decode
first=$(sed -n 's/^  - "\(.*\)"$/\1/p' "$dataset/dataset.yaml" | head -n 1)
"$tb" synth --preview "$dataset/$first"
# A patient that fails is a row with its message (exit 1), not the end of the job.
"$tb" poses --dataset "$dataset" --out "$out/poses" >/dev/null ||
  echo "run: pose selection failed for some patients: see $out/poses/pose_selection.csv"
"$tb" segment --dataset "$dataset" --out "$out/segmentation" --debug-images >/dev/null ||
  echo "run: segmentation failed for some patients: see $out/segmentation/segmentation_jaccard.csv"
echo "run: pose curves in $out/poses/pose_curves, segmentation overlays in $out/segmentation/debug"

run="$out/sweep"
mode=--fresh
if [ "${RESUME:-0}" = 1 ]; then mode=--resume; fi
"$tb" sweep --dataset "$dataset" --sweep thesis --out "$run" --jobs "$(nproc)" "$mode"
"$tb" report --run "$run"
