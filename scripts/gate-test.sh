#!/usr/bin/env bash
# Shows that the accuracy gate bites: a small sweep of the ci patients (S3 x M3, M4) is the
# baseline; the same sweep again must pass `torsobench check`, and each injected regression —
# pose picks moved, the statistical outlier removal off, the fine registration stopped after two
# iterations — must fail it, naming the cells and the metric that moved.
# Usage: scripts/gate-test.sh [CI_DATASET]   (default: build/ci-dataset, as test.sh makes it)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build_dir="${BUILD_DIR:-$root/build}"
tb="$build_dir/apps/torsobench"
dataset="${1:-$build_dir/ci-dataset}"
work="$build_dir/gate-test"
rm -rf "$work"
mkdir -p "$work/sor_off"

write_sweep() {  # FILE [extra YAML lines]
  local file="$1"
  shift
  {
    echo "name: gate"
    echo "description: the gate test's sweep (scripts/gate-test.sh)"
    echo "patients: all"
    echo "scenarios: [S3]"
    echo "methods: [M3, M4]"
    echo "profile: default"
    echo "cell_time_cap_s: 120"
    for line in "$@"; do echo "$line"; done
  } > "$file"
}
write_sweep "$work/gate.yaml"
write_sweep "$work/poses_moved.yaml" "stages:" "  pose: {lateral_level: 0.9}"
write_sweep "$work/two_iterations.yaml" "params: {max_iterations: 2}"
# S3 with the outlier removal of the whole clouds (wPC) off; found beside its sweep file.
sed 's/\(wpc: {.*\)outlier_removal: true/\1outlier_removal: false/' \
  "$root/scenarios/S3.yaml" > "$work/sor_off/S3.yaml"
write_sweep "$work/sor_off/gate.yaml"

sweep() {  # NAME SWEEP_FILE
  "$tb" sweep --dataset "$dataset" --sweep "$2" --out "$work/$1" --jobs "$(nproc)" --fresh \
    --no-models > "$work/$1.log" 2>&1 || { cat "$work/$1.log" >&2; exit 1; }
}
check() {  # NAME -> the check's output in $work/NAME.check; its exit code
  "$tb" check --run "$work/$1" --baseline "$work/baseline.yaml" > "$work/$1.check" 2>&1
}

sweep reference "$work/gate.yaml"
"$tb" check --run "$work/reference" --baseline "$work/baseline.yaml" --update > /dev/null

failures=0
sweep unchanged "$work/gate.yaml"
if check unchanged; then
  echo "gate-test: unchanged run passes: $(tail -n 1 "$work/unchanged.check")"
else
  echo "gate-test: FAILED: the unchanged run does not pass the gate:" >&2
  cat "$work/unchanged.check" >&2
  failures=$((failures + 1))
fi

expect_failure() {  # NAME SWEEP_FILE METRIC_PATTERN
  sweep "$1" "$2"
  if check "$1"; then
    echo "gate-test: FAILED: injected regression '$1' passes the gate" >&2
    failures=$((failures + 1))
  elif ! grep -E "^REGRESSION +CI_[0-9]+/S3/M[34].* +($3) " "$work/$1.check" > /dev/null; then
    echo "gate-test: FAILED: '$1' fails the gate without naming a cell and $3:" >&2
    cat "$work/$1.check" >&2
    failures=$((failures + 1))
  else
    echo "gate-test: '$1' fails the gate: $(grep -c '^REGRESSION' "$work/$1.check") regression(s)," \
      "e.g. $(grep -E -m 1 "^REGRESSION +CI_[0-9]+/S3/M[34].* +($3) " "$work/$1.check" |
        tr -s ' ')"
  fi
}
expect_failure poses_moved "$work/poses_moved.yaml" "pose_hit_[a-z]+"
expect_failure sor_off "$work/sor_off/gate.yaml" "[a-z_]+_mm"
expect_failure two_iterations "$work/two_iterations.yaml" "rotation_error_[a-z]+_deg"
[ "$failures" -eq 0 ] || { echo "gate-test: $failures failure(s)" >&2; exit 1; }
echo "gate-test: the gate passes the unchanged run and fails each injected regression"
