#include "pipeline/pose/patient_poses.hpp"

#include <chrono>

namespace tb::pose {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

std::vector<std::int64_t> timestamps(const std::vector<io::FrameRef>& frames) {
  std::vector<std::int64_t> t;
  t.reserve(frames.size());
  for (const auto& f : frames) t.push_back(f.timestamp_ms);
  return t;
}

}  // namespace

PatientPoses select_patient_poses(const io::Patient& patient, const PoseParams& pose,
                                  const pairing::PairingParams& pairing_params) {
  pose.validate();
  pairing_params.validate();
  PatientPoses out;
  auto t0 = std::chrono::steady_clock::now();
  const auto& depth = patient.depth_frames();
  const auto& color = patient.color_frames();
  const auto depth_fp = pairing::file_fingerprints(depth);
  const auto color_fp = pairing::file_fingerprints(color);
  out.pairing =
      pairing::pair_by_timestamp(timestamps(depth), pairing::repeats_of(depth_fp),
                                 timestamps(color), pairing::repeats_of(color_fp), pairing_params);
  out.read_ms = ms_since(t0);

  const auto& pairs = out.pairing.pairs;
  out.measures.resize(pairs.size());
  std::vector<std::string> errors(pairs.size());
  std::vector<double> decode_ms(pairs.size(), 0.0), measure_ms(pairs.size(), 0.0);
  const auto n = static_cast<long>(pairs.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    try {
      const auto a = std::chrono::steady_clock::now();
      const cv::Mat d = patient.read_depth(pairs[k].depth_index);
      const auto b = std::chrono::steady_clock::now();
      out.measures[k] = measure_frame(d, pose);
      decode_ms[k] = std::chrono::duration<double, std::milli>(b - a).count();
      measure_ms[k] = ms_since(b);
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    // Rethrow outside the parallel region, as the loader's own error.
    if (!errors[k].empty()) (void)patient.read_depth(pairs[k].depth_index);
  }
  // The loop's wall time, split between decoding and measuring in proportion to their CPU time.
  const double loop_ms = ms_since(t0) - out.read_ms;
  double dsum = 0.0, msum = 0.0;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    dsum += decode_ms[k];
    msum += measure_ms[k];
  }
  const double share = dsum + msum > 0.0 ? msum / (dsum + msum) : 0.0;
  out.read_ms += loop_ms * (1.0 - share);
  out.select_ms = loop_ms * share;

  t0 = std::chrono::steady_clock::now();
  out.selection = select_poses(out.measures, pose);
  out.select_ms += ms_since(t0);
  if (out.selection.ok()) {
    for (int v = 0; v < 3; ++v) {
      const std::size_t di = pairs[out.selection.index[static_cast<std::size_t>(v)]].depth_index;
      out.depth_index[static_cast<std::size_t>(v)] = di;
      out.frame_ids[static_cast<std::size_t>(v)] = depth[di].id;
    }
  }
  return out;
}

}  // namespace tb::pose
