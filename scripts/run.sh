#!/usr/bin/env bash
# The main job: installs what is missing, builds (Release), generates the default synthetic
# dataset (preset thesis7, seed 1), validates it with `torsobench inspect` and writes contact
# sheets of the first patient. (The scenario sweep and the report join here as they land.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
out="${OUT_DIR:-$root/runs/default}"
preset="${PRESET:-thesis7}"
tb="$build_dir/apps/torsobench"

"$root/scripts/build.sh"

dataset="$out/dataset"
if [ -f "$dataset/.complete-$preset" ]; then
  echo "run: reusing $dataset (delete it to regenerate)"
else
  rm -rf "$dataset"
  "$tb" synth --preset "$preset" --seed 1 --out "$dataset"
  touch "$dataset/.complete-$preset"
fi
"$tb" inspect --dataset "$dataset" --no-decode
first=$(sed -n 's/^  - "\(.*\)"$/\1/p' "$dataset/dataset.yaml" | head -n 1)
"$tb" synth --preview "$dataset/$first"
