#include "pipeline/pose/patient_poses.hpp"

#include <chrono>

#include "pipeline/io/images.hpp"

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
  // One parallel pass over the depth files: each is read once, fingerprinted (repeats) and
  // decoded and measured from the same bytes. Frames that pairing then drops (repeats, no color
  // within the gap: a few percent) are measured for nothing, which is cheaper than reading the
  // others twice.
  std::vector<std::uint64_t> depth_fp(depth.size(), 0);
  std::vector<FrameMeasure> measures(depth.size());
  std::vector<std::string> errors(depth.size());
  std::vector<double> read_ms(depth.size(), 0.0), measure_ms(depth.size(), 0.0);
  const auto n = static_cast<long>(depth.size());
#pragma omp parallel for schedule(dynamic, 4)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    try {
      const auto a = std::chrono::steady_clock::now();
      const std::vector<unsigned char> bytes = io::read_file_bytes(depth[k].path);
      depth_fp[k] = pairing::fingerprint(bytes);
      const cv::Mat d = io::decode_depth_png(bytes, depth[k].path, patient.depth_size());
      const auto b = std::chrono::steady_clock::now();
      measures[k] = measure_frame(d, pose);
      read_ms[k] = std::chrono::duration<double, std::milli>(b - a).count();
      measure_ms[k] = ms_since(b);
    } catch (const std::exception& e) {
      errors[k] = e.what();
    }
  }
  for (std::size_t k = 0; k < depth.size(); ++k) {
    // Rethrow outside the parallel region, as the loader's own error.
    if (!errors[k].empty()) (void)patient.read_depth(k);
  }
  const auto color_fp = pairing::file_fingerprints(color);
  out.pairing =
      pairing::pair_by_timestamp(timestamps(depth), pairing::repeats_of(depth_fp),
                                 timestamps(color), pairing::repeats_of(color_fp), pairing_params);
  out.measures.reserve(out.pairing.pairs.size());
  for (const auto& pr : out.pairing.pairs) out.measures.push_back(measures[pr.depth_index]);
  // The wall time, split between reading and measuring in proportion to their CPU time.
  const double wall_ms = ms_since(t0);
  double rsum = 0.0, msum = 0.0;
  for (std::size_t k = 0; k < depth.size(); ++k) {
    rsum += read_ms[k];
    msum += measure_ms[k];
  }
  const double share = rsum + msum > 0.0 ? msum / (rsum + msum) : 0.0;
  out.read_ms = wall_ms * (1.0 - share);
  out.select_ms = wall_ms * share;

  t0 = std::chrono::steady_clock::now();
  out.selection = select_poses(out.measures, pose);
  out.select_ms += ms_since(t0);
  if (out.selection.status == PoseStatus::OutOfFrame) {
    // Name the frame as the dataset does.
    const std::size_t di = out.pairing.pairs[out.selection.index[1]].depth_index;
    out.selection.message +=
        "; depth frame " + depth[di].id_text + " (" + depth[di].path.filename().string() + ")";
  }
  if (out.selection.ok()) {
    for (int v = 0; v < 3; ++v) {
      const std::size_t di =
          out.pairing.pairs[out.selection.index[static_cast<std::size_t>(v)]].depth_index;
      out.depth_index[static_cast<std::size_t>(v)] = di;
      out.frame_ids[static_cast<std::size_t>(v)] = depth[di].id;
    }
  }
  return out;
}

}  // namespace tb::pose
