#include "scenarios/patient_context.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cstdint>
#include <stdexcept>

#include "eval/pose_hits.hpp"
#include "pipeline/model/clinical.hpp"
#include "pipeline/model/segmentation_eval.hpp"
#include "scenarios/cell_columns.hpp"

namespace tb::sweep::detail {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void fill_patient(PatientContext& c, const fs::path& dataset, const std::string& id,
                  const model::ReconstructOptions& o, bool clinical) {
  c.patient.emplace(io::Patient::open(dataset, id));
  const io::Patient& p = *c.patient;
  c.base.set("site", p.info().site);
  const auto frames = static_cast<std::int64_t>(p.depth_frames().size());
  c.base.set("footage_frames", std::to_string(frames));
  const auto t = Clock::now();
  c.poses = pose::select_patient_poses(p, o.pose, o.pairing);
  c.time_poses_ms = std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  const double sigma = c.poses->selection.sigma_frames;
  if (sigma > 0.0) {
    c.base.set("pose_sigma_frames", sigma);
    if (sigma != o.pose.smoothing_sigma_frames) {
      c.pose_note =
          fmt::format("pose selection: sigma adapted from {:g} to {:g} frames ({} paired)",
                      o.pose.smoothing_sigma_frames, sigma, c.poses->pairing.pairs.size());
    }
  }
  const char* names[3] = {"left", "frontal", "right"};
  const std::optional<io::PoseAnnotations> annotations =
      p.has_pose_annotations() ? std::optional<io::PoseAnnotations>(p.read_pose_annotations())
                               : std::nullopt;
  if (annotations) {
    const io::PoseAnnotations& a = *annotations;
    for (const io::View v : io::kViews) {
      const auto k = static_cast<std::size_t>(v);
      const std::string n = names[k];
      if (!c.poses->selection.ok()) {
        c.base.set_flag("pose_hit_" + n, false);  // a failed selection misses every pose
        continue;
      }
      const auto& iv = a.interval(v);
      const eval::PoseHit h = eval::evaluate_pose(c.poses->frame_ids[k], iv.first, iv.last, frames);
      c.base.set_flag("pose_hit_" + n, h.hit);
      c.base.set("pose_distance_" + n + "_frames", static_cast<double>(h.distance_frames));
      c.base.set("pose_distance_" + n + "_pct", h.distance_pct);
    }
  }
  if (annotations && annotations->manual) {
    const model::SegmentationEvaluation e = model::evaluate_segmentation(p, o.segmentation);
    for (std::size_t k = 0; k < model::kEvaluatedSegments.size(); ++k) {
      if (!e.scores[k]) continue;
      const std::string s = model::kEvaluatedSegments[k];
      c.base.set("jaccard_" + s, e.scores[k]->jaccard);
      c.base.set("dice_" + s, e.scores[k]->dice);
      c.base.set("missing_area_" + s + "_pct", e.scores[k]->missing_pct);
    }
  }
  c.reference = model::load_reference(p);
  if (clinical && c.reference && c.reference->breasts) {
    try {
      set_clinical(c.base,
                   model::measure_breasts(c.reference->mesh.vertices, c.reference->mesh.faces,
                                          *c.reference->breasts),
                   *c.reference->breasts, "reference_");
    } catch (const std::invalid_argument& e) {
      c.pose_note += (c.pose_note.empty() ? "" : "; ") +
                     std::string("no clinical measures on the reference: ") + e.what();
    }
  }
}

}  // namespace tb::sweep::detail
