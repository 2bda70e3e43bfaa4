#!/usr/bin/env bash
# The README's test command (and CI's, through .ci/run): builds torsobench, checks every C++ file
# against .clang-format, runs the unit and integration tests through ctest, then the `ci` sweep
# on the `ci` synthetic preset and the accuracy gate against the committed baseline
# (reports/baselines/ci.yaml).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
tb="$build_dir/apps/torsobench"

"$root/scripts/build.sh"  # installs what is missing, clang-format included
# The repository's .clang-format is law: a file that differs from it fails the run.
if command -v clang-format >/dev/null 2>&1 && git -C "$root" rev-parse --git-dir >/dev/null 2>&1; then
  mapfile -t sources < <(git -C "$root" ls-files '*.cpp' '*.hpp' '*.h')
  (cd "$root" && clang-format --dry-run --Werror "${sources[@]}") ||
    { echo "test: files differ from .clang-format (clang-format -i them)" >&2; exit 1; }
fi
ctest --test-dir "$build_dir" --output-on-failure --parallel "$(nproc)"
# Sizes a reader can hold (functions over 80 lines, files over 600 outside tests/): a report,
# not a gate (docs/known_limits.md, "Sizes").
if command -v python3 >/dev/null 2>&1; then python3 "$root/scripts/sizes.py" || true; fi

# The ci dataset, made again when the generator changed.
dataset="$build_dir/ci-dataset"
# shellcheck source=lib/dataset.sh
source "$root/scripts/lib/dataset.sh"
ensure_dataset "$tb" ci "$dataset" >/dev/null
run="$build_dir/runs/ci"
"$tb" sweep --dataset "$dataset" --sweep ci --out "$run" --jobs "$(nproc)" --fresh --no-models
"$tb" report --run "$run" >/dev/null
# The report renders in headless chromium with every image; a machine without chromium skips it.
rc=0
"$root/scripts/check-report.sh" "$run/report.html" || rc=$?
if [ "$rc" -eq 3 ]; then
  echo "test: the report's render check was skipped (no headless chromium)"
elif [ "$rc" -ne 0 ]; then
  exit "$rc"
fi
"$tb" check --run "$run" --baseline "$root/reports/baselines/ci.yaml"
"$root/scripts/gate-test.sh" "$dataset"  # the gate fails injected regressions, passes a rerun
