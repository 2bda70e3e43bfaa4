#!/usr/bin/env bash
# The main job. For now: build, write a small dataset, and validate it with `torsobench inspect`.
# (The synthetic generator and the sweep replace the fixture dataset as they land.)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
out="${OUT_DIR:-$root/runs/default}"

"$root/scripts/build.sh"

rm -rf "$out/dataset"
"$build_dir/tests/make_fixture_dataset" "$out/dataset" 3 60
"$build_dir/apps/torsobench" inspect --dataset "$out/dataset"
