#!/usr/bin/env bash
# Builds unit tests with AddressSanitizer + UndefinedBehaviorSanitizer (g++) into build-asan/ and
# runs them; any report fails the run. CI runs it after scripts/test.sh (.ci/run).
# Eigen switches to its own aligned allocator when it sees ASan (__SANITIZE_ADDRESS__), while
# Debian's PCL was built with the glibc one: a PCL container allocated inside libpcl and freed
# in an instrumented file then looks like a heap overflow. EIGEN_MALLOC_ALREADY_ALIGNED=1 keeps
# the instrumented code on the same allocator as PCL (ASan's malloc is 16-byte aligned, which is
# what Eigen needs here). docs/hardening.md has the details.
# Usage: scripts/sanitize.sh [TEST_TARGET...]   (default: the tests listed below)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
asan_dir="${ASAN_BUILD_DIR:-$root/build-asan}"
release_dir="${BUILD_DIR:-$root/build}"
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(test_io test_eval test_ground_truth)

"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" torsobench >/dev/null  # the CLI that test_io runs (not instrumented)
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
generator=()
if command -v ninja >/dev/null 2>&1 && [ ! -f "$asan_dir/Makefile" ]; then generator=(-G Ninja); fi
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
flags+=" -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
cmake -S "$root" -B "$asan_dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g -DNDEBUG" \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" -DTORSOBENCH_BUILD_BENCHMARKS=OFF \
  -DTORSOBENCH_TEST_CLI="$release_dir/apps/torsobench" >/dev/null
build_targets=()
for t in "${targets[@]}"; do build_targets+=(--target "$t"); done
start=$(date +%s)
cmake --build "$asan_dir" --parallel "$(nproc)" "${build_targets[@]}"
echo "sanitize: built ${targets[*]} in $(( $(date +%s) - start )) s"

# Leaks count; a report of either sanitizer ends the test with an error.
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
failed=0
start=$(date +%s)
for t in "${targets[@]}"; do
  # ctest runs each test case in its own process, as many at once as there are cores; the
  # executable name is the case's label (tests/CMakeLists.txt).
  if ! ctest --test-dir "$asan_dir" --parallel "$(nproc)" --timeout 900 -L "^$t\$" --no-tests=error \
      --output-on-failure >"$asan_dir/$t.log" 2>&1; then
    echo "sanitize: $t FAILED (see $asan_dir/$t.log)" >&2
    grep -m8 -E "ERROR: AddressSanitizer|runtime error|LeakSanitizer|Failed|\*\*\*" \
      "$asan_dir/$t.log" >&2 || true
    failed=1
  else
    echo "sanitize: $t clean ($(grep -o '[0-9]* tests failed out of [0-9]*' "$asan_dir/$t.log" || true))"
  fi
done
echo "sanitize: tests ran in $(( $(date +%s) - start )) s"
exit "$failed"
