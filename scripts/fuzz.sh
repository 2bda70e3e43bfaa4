#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz (clang, ASan + UBSan) into build-fuzz/ and runs
# each for SECONDS (default 60) from seed corpora made of a generated `ci` patient and the
# repository's own files. Fails on any finding: a crash, an escaped exception, a hang (one input
# over 10 s), a leak or a memory blow-up (2 GB); the input is saved under tests/fuzz/findings/.
# Usage: scripts/fuzz.sh [SECONDS] [TARGET...]   (targets: ply yaml text image deflate)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(ply yaml text image deflate)
fuzz_dir="${FUZZ_BUILD_DIR:-$root/build-fuzz}"
release_dir="${BUILD_DIR:-$root/build}"

"$root/scripts/install-deps.sh"
"$root/scripts/install-deps.sh" clang libclang-rt-14-dev
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$root}" CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
generator=()
if command -v ninja >/dev/null 2>&1 && [ ! -f "$fuzz_dir/Makefile" ]; then generator=(-G Ninja); fi
CC=clang CXX=clang++ cmake -S "$root" -B "$fuzz_dir" "${generator[@]}" -DTORSOBENCH_FUZZ=ON \
  -DTORSOBENCH_BUILD_TESTS=OFF -DTORSOBENCH_BUILD_BENCHMARKS=OFF -DCMAKE_BUILD_TYPE= -DCGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE=TRUE >/dev/null
build_targets=(--target fuzz_seeds)
for t in "${targets[@]}"; do build_targets+=(--target "fuzz_$t"); done
cmake --build "$fuzz_dir" --parallel "$(nproc)" "${build_targets[@]}"

# Seeds from one short generated patient (the release build's generator).
"$root/scripts/build.sh" torsobench >/dev/null
seed_data="$fuzz_dir/seed-patient"
if [ ! -f "$seed_data/.complete" ]; then
  rm -rf "$seed_data"
  "$release_dir/apps/torsobench" synth --preset ci --seed 1 --patients 1 --frames 40 \
    --out "$seed_data" >/dev/null
  touch "$seed_data/.complete"
fi
patient=$(find "$seed_data" -mindepth 1 -maxdepth 1 -type d | sort | head -1)
corpus="$fuzz_dir/corpus"
ASAN_OPTIONS=detect_leaks=0 "$fuzz_dir/tests/fuzz/fuzz_seeds" "$patient" "$root" "$corpus/seeds"

findings="$root/tests/fuzz/findings"
mkdir -p "$findings"
dict_of() {
  case "$1" in ply) echo ply ;; yaml) echo yaml ;; text) echo text ;; *) echo image ;; esac
}
failed=0
for t in "${targets[@]}"; do
  work="$corpus/$t"  # grows from run to run; the seeds are read-only input
  mkdir -p "$work"
  log="$fuzz_dir/fuzz_$t.log"
  echo "fuzz: $t for ${seconds}s"
  rc=0
  (cd "$fuzz_dir" && ASAN_OPTIONS=detect_leaks=1:allocator_may_return_null=1 \
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$fuzz_dir/tests/fuzz/fuzz_$t" "$work" "$corpus/seeds/$t" \
      -dict="$root/tests/fuzz/dict/$(dict_of "$t").dict" -max_total_time="$seconds" \
      -timeout=10 -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 \
      -artifact_prefix="$findings/${t}-" >"$log" 2>&1) || rc=$?
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo "?")
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $t FAILED after $runs runs (exit $rc); see $log and $findings" >&2
    grep -m5 -E "ERROR|fuzz finding|SUMMARY|runtime error" "$log" >&2 || true
    failed=1
  else
    echo "fuzz: $t ok, $runs runs"
  fi
done
exit "$failed"
