#!/usr/bin/env bash
# Installs what is missing, then configures and builds torsobench in Release into build/.
# Used by run.sh and test.sh; safe to call on its own. BUILD_DIR overrides the folder.
# Arguments name the targets to build (run.sh needs only `torsobench`); none: everything.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"

"$root/scripts/install-deps.sh"

# ccache (when installed, CMakeLists.txt uses it) keys on paths relative to the checkout, so
# a second clone on the same machine reuses the first one's compiled objects.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"

generator=()
if command -v ninja >/dev/null 2>&1 && [ ! -f "$build_dir/Makefile" ]; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build_dir" --parallel "$(nproc)" "${targets[@]}"
