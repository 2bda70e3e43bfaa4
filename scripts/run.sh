#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release), generates the default synthetic
# dataset (preset thesis7, seed 1), validates it with `torsobench inspect`, writes contact
# sheets of the first patient, then runs pose selection and segmentation with their evaluations
# (thesis tables 5.1 / 5.2 and B.1, B.3-B.5), and reconstructs the first patient under S2 with
# M3. (The scenario sweep and the report join here as they land.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
out="${OUT_DIR:-$root/runs/default}"
preset="${PRESET:-thesis7}"
tb="$build_dir/apps/torsobench"

"$root/scripts/build.sh"

dataset="$out/dataset"
# The marker names the generator's version (the git tree of ground_truth/), so a dataset left by
# an older generator is made again.
generator=$(git -C "$root" rev-parse --short HEAD:ground_truth 2>/dev/null || echo unknown)
marker="$dataset/.complete-$preset-$generator"
if [ -f "$marker" ]; then
  echo "run: reusing $dataset (delete it to regenerate)"
else
  rm -rf "$dataset"
  "$tb" synth --preset "$preset" --seed 1 --out "$dataset"
  touch "$marker"
fi
"$tb" inspect --dataset "$dataset" --no-decode
first=$(sed -n 's/^  - "\(.*\)"$/\1/p' "$dataset/dataset.yaml" | head -n 1)
"$tb" synth --preview "$dataset/$first"
"$tb" poses --dataset "$dataset" --out "$out/poses"
"$tb" segment --dataset "$dataset" --out "$out/segmentation" --debug-images
"$tb" reconstruct --dataset "$dataset" --patient "$first" --scenario S2 --method M3 --out "$out/reconstruct/$first"
