// Pose selection (thesis §4.2) on a 500-frame sequence: the algorithm on decoded frames (the
// thesis needed 25 s per patient in MATLAB; the target here is <= 1 s), and the whole stage with
// pairing and decoding from disk. Frames come from a synthetic patient generated at start-up
// (100 distinct frames, cycled to 500), or from TORSOBENCH_BENCH_PATIENT=DATASET_DIR/PATIENT_ID.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "ground_truth/synth.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/pose/patient_poses.hpp"
#include "tests/support/temp_dir.hpp"

namespace {

namespace fs = std::filesystem;

const tb::io::Patient& patient() {
  static const tb::testing::TempDir dir("torsobench_bench_pose");
  static const tb::io::Patient p = [] {
    if (const char* own = std::getenv("TORSOBENCH_BENCH_PATIENT")) {
      const fs::path path(own);
      return tb::io::Patient::open(path.parent_path(), path.filename().string());
    }
    tb::io::DatasetInfo info;
    info.name = "bench";
    info.patients = {"B_POSE"};
    tb::io::write_dataset_info(dir.path(), info);
    tb::gt::synthesize_patient(dir.path(), {"B_POSE", "bench", 100, 1, 0}, tb::gt::SynthOptions{});
    return tb::io::Patient::open(dir.path(), "B_POSE");
  }();
  return p;
}

constexpr std::size_t kFrames = 500;

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> f = [] {
    const auto& p = patient();
    const auto all = p.read_depth_range(0, p.depth_frames().size());
    std::vector<cv::Mat> out;
    for (std::size_t i = 0; i < kFrames; ++i) out.push_back(all[i % all.size()]);
    return out;
  }();
  return f;
}

// Measuring every frame (OpenMP, as the stage does) and selecting from the curve.
void BM_PoseSelection500Frames(benchmark::State& state) {
  const auto& f = frames();
  const tb::pose::PoseParams params;
  for (auto _ : state) {
    std::vector<tb::pose::FrameMeasure> m(f.size());
    const auto n = static_cast<long>(f.size());
#pragma omp parallel for schedule(dynamic, 4)
    for (long i = 0; i < n; ++i)
      m[static_cast<std::size_t>(i)] =
          tb::pose::measure_frame(f[static_cast<std::size_t>(i)], params);
    benchmark::DoNotOptimize(tb::pose::select_poses(m, params).index);
  }
}
BENCHMARK(BM_PoseSelection500Frames)->Unit(benchmark::kMillisecond)->MinTime(2.0)->UseRealTime();

// One frame on one thread.
void BM_MeasureFrame(benchmark::State& state) {
  const auto& f = frames();
  std::size_t i = 0;
  for (auto _ : state)
    benchmark::DoNotOptimize(tb::pose::measure_frame(f[i++ % f.size()], tb::pose::PoseParams{}));
}
BENCHMARK(BM_MeasureFrame)->Unit(benchmark::kMicrosecond);

// The whole stage on the patient on disk: fingerprints, pairing, decoding, measuring, selecting.
void BM_PatientPosesFromDisk(benchmark::State& state) {
  const auto& p = patient();
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        tb::pose::select_patient_poses(p, tb::pose::PoseParams{}, tb::pairing::PairingParams{}));
  }
  state.counters["frames"] = static_cast<double>(p.depth_frames().size());
}
BENCHMARK(BM_PatientPosesFromDisk)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
