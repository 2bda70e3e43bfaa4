#include "pipeline/model/segmentation_eval.hpp"

#include <stdexcept>

namespace tb::model {

SegmentationEvaluation evaluate_segmentation(const io::Patient& patient,
                                             const seg::SegmentationParams& params) {
  if (!patient.has_pose_annotations()) {
    throw std::runtime_error(patient.paths().poses_yaml.string() +
                             ": missing; the manual picks are needed to evaluate segmentation");
  }
  const io::PoseAnnotations poses = patient.read_pose_annotations();
  if (!poses.manual) {
    throw std::runtime_error(patient.paths().poses_yaml.string() +
                             ": no `manual` picks to segment");
  }
  SegmentationEvaluation e;
  for (const io::View v : io::kViews) {
    const std::int64_t id = (*poses.manual)[static_cast<std::size_t>(v)];
    const auto index = patient.depth_index(id);
    if (!index) {
      throw std::runtime_error(patient.paths().poses_yaml.string() + ": manual " + io::view_key(v) +
                               " frame " + std::to_string(id) + " is not a depth frame");
    }
    e.depth[static_cast<std::size_t>(v)] = patient.read_depth(*index);
  }
  e.frontal = seg::segment_frontal(e.depth[1], patient.calibration().depth.fy, params);
  if (!e.frontal.ok()) {
    e.status = "failed";
    e.message = std::string("frontal: ") + e.frontal.message;
  } else {
    if (!e.frontal.message.empty()) e.message = "frontal: " + e.frontal.message;
    e.automatic[0] = e.frontal.wpc;
    e.automatic[1] = e.frontal.rpc;
    const std::array<io::View, 2> laterals = {io::View::Right, io::View::Left};
    for (std::size_t k = 0; k < laterals.size(); ++k) {
      seg::LateralSegmentation& l = e.lateral[k];
      l = seg::segment_lateral(
          e.depth[static_cast<std::size_t>(laterals[k])],
          laterals[k] == io::View::Left ? seg::LateralView::Left : seg::LateralView::Right,
          e.frontal.top, e.frontal.bottom, params);
      if (l.ok()) {
        e.automatic[k + 2] = l.rpc;
      } else {
        e.status = "failed";
        e.message += (e.message.empty() ? "" : "; ") + std::string(io::view_key(laterals[k])) +
                     ": " + l.message;
      }
    }
  }
  for (std::size_t k = 0; k < kEvaluatedSegments.size(); ++k) {
    if (e.automatic[k].empty() || !patient.has_mask(kEvaluatedSegments[k])) continue;
    e.scores[k] = eval::compare_masks(patient.read_mask(kEvaluatedSegments[k]), e.automatic[k]);
  }
  return e;
}

}  // namespace tb::model
