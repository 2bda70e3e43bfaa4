// Depth-frame decoding throughput on a 300-frame patient written by the fixture generator
// (640x480, 1.5 mm of noise on every pixel, then Kinect v1 disparity quantisation), and on a
// patient of your own: TORSOBENCH_BENCH_PATIENT=DATASET_DIR/PATIENT_ID (e.g. a synthetic one).
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "pipeline/io/patient.hpp"
#include "tests/support/fixture_dataset.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

const tb::io::Patient& patient() {
  static const tb::testing::TempDir dir("torsobench_bench_io");
  static const tb::io::Patient p = [] {
    tb::testing::write_fixture_dataset(dir.path(), {1, 300, true, 1, 1.5});
    return tb::io::Patient::open(dir.path(), "P001");
  }();
  return p;
}

void set_rate(benchmark::State& state, std::size_t frames) {
  state.counters["frames_per_s"] = benchmark::Counter(
      static_cast<double>(frames), benchmark::Counter::kIsIterationInvariantRate);
}

// One frame after another on one thread.
void BM_DecodeDepthSequential(benchmark::State& state) {
  const auto& p = patient();
  const std::size_t n = p.depth_frames().size();
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) benchmark::DoNotOptimize(p.read_depth(i).data);
  }
  set_rate(state, n);
}
BENCHMARK(BM_DecodeDepthSequential)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// The whole patient in chunks of 32 frames through read_depth_range (all cores).
void BM_DecodeDepthPatient(benchmark::State& state) {
  const auto& p = patient();
  const std::size_t n = p.depth_frames().size();
  for (auto _ : state) {
    for (std::size_t first = 0; first < n; first += 32) {
      auto frames = p.read_depth_range(first, std::min<std::size_t>(32, n - first));
      benchmark::DoNotOptimize(frames.data());
    }
  }
  set_rate(state, n);
}
BENCHMARK(BM_DecodeDepthPatient)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// The first 300 frames of TORSOBENCH_BENCH_PATIENT; Arg 0: one after another, 1: in chunks of
// 32 through read_depth_range.
void BM_DecodeDepthOwnPatient(benchmark::State& state) {
  const char* env = std::getenv("TORSOBENCH_BENCH_PATIENT");
  if (!env) {
    state.SkipWithError("set TORSOBENCH_BENCH_PATIENT=DATASET_DIR/PATIENT_ID");
    return;
  }
  const std::filesystem::path dir(env);
  const auto p = tb::io::Patient::open(dir.parent_path(), dir.filename().string());
  const std::size_t n = std::min<std::size_t>(300, p.depth_frames().size());
  for (auto _ : state) {
    if (state.range(0) == 0) {
      for (std::size_t i = 0; i < n; ++i) benchmark::DoNotOptimize(p.read_depth(i).data);
    } else {
      for (std::size_t first = 0; first < n; first += 32) {
        auto frames = p.read_depth_range(first, std::min<std::size_t>(32, n - first));
        benchmark::DoNotOptimize(frames.data());
      }
    }
  }
  set_rate(state, n);
}
BENCHMARK(BM_DecodeDepthOwnPatient)
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
