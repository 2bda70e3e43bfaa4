#include "scenarios/cell_columns.hpp"

#include <fmt/format.h>

#include <chrono>
#include <optional>
#include <stdexcept>
#include <vector>

#include "pipeline/model/color_correction.hpp"
#include "pipeline/model/quality.hpp"
#include "pipeline/surface/surface.hpp"
#include "reports/consensus.hpp"

namespace tb::sweep::detail {
namespace {

using Clock = std::chrono::steady_clock;
using reports::ResultRow;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// The breasts' nipples (in the reference's frame) in the model's.
model::Nipples nipples_in_model_frame(const model::ReferenceScan& reference,
                                      const model::Reconstruction& r,
                                      const model::FrontalShare* share) {
  const Eigen::Matrix4d T_model_reference =
      model::reference_placement(reference, r.views[1].depth_frame_id, share).inverse();
  model::Nipples out;
  for (std::size_t s = 0; s < 2; ++s)
    out[s] = (T_model_reference * reference.breasts->sides[s].nipple.homogeneous()).head<3>();
  return out;
}

}  // namespace

// The clinical measures (schema 6, docs/clinical.md) of a surface against the truth: each
// breast's volume and its error (in % but for a mastectomy's, whose truth is a hollow of a few
// mL), the nipples' errors, the asymmetry's, the inter-nipple and notch-to-nipple distances',
// the folds' height difference's. `prefix` "reference_": the reference scan's own volume and
// nipple errors, what the measure costs before any reconstruction.
void set_clinical(ResultRow& row, const model::ClinicalMeasures& m, const model::BreastsTruth& t,
                  const std::string& prefix) {
  const model::ClinicalMeasures truth = model::truth_measures(t);
  for (std::size_t s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "left" : "right";
    const double error_ml = (m.volume_mm3[s] - truth.volume_mm3[s]) / 1e3;
    if (prefix.empty()) {
      row.set("breast_volume_" + side + "_ml", m.volume_mm3[s] / 1e3);
      row.set("breast_volume_error_" + side + "_ml", error_ml);
      row.set("treatment_" + side, t.sides[s].treatment);
    }
    if (t.sides[s].treatment != "mastectomy" && truth.volume_mm3[s] > 0.0)
      row.set(prefix + "breast_volume_error_" + side + "_pct",
              100.0 * error_ml * 1e3 / truth.volume_mm3[s]);
    if (t.sides[s].treatment != "mastectomy")
      row.set(prefix + "nipple_error_" + side + "_mm", (m.nipple[s] - truth.nipple[s]).norm());
    if (prefix.empty() && t.sides[s].treatment != "mastectomy")
      row.set("notch_nipple_error_" + side + "_mm",
              m.notch_to_nipple_mm[s] - truth.notch_to_nipple_mm[s]);
  }
  if (!prefix.empty()) return;
  if (t.sides[0].treatment != "mastectomy" && t.sides[1].treatment != "mastectomy") {
    row.set("volume_asymmetry_error_pp", m.asymmetry_pct - truth.asymmetry_pct);
    row.set("inter_nipple_error_mm", m.inter_nipple_mm - truth.inter_nipple_mm);
  }
  row.set("fold_difference_error_mm", m.fold_difference_mm - truth.fold_difference_mm);
}

void set_registration(ResultRow& row, const std::string& side, const model::LateralResult& lr) {
  const reg::ViewRegistration& v = lr.registration;
  row.set("rotation_error_" + side + "_deg", lr.rotation_error_deg);
  row.set("translation_error_" + side + "_mm", lr.translation_error_mm);
  row.set("pre_rotation_error_" + side + "_deg", lr.pre_rotation_error_deg);
  row.set("pre_translation_error_" + side + "_mm", lr.pre_translation_error_mm);
  row.set("coarse_rotation_error_" + side + "_deg", lr.coarse_rotation_error_deg);
  row.set("coarse_translation_error_" + side + "_mm", lr.coarse_translation_error_mm);
  row.set_flag("converged_" + side, v.fine.converged);
  row.set("reason_" + side, v.fine.reason);
  row.set("iterations_" + side, std::to_string(v.fine.iterations));
  row.set("fitness_" + side + "_mm2", v.fine.fitness);
  row.set("inlier_rms_" + side + "_mm", v.fine.inlier_rms_mm);
  row.set_flag("identity_flag_" + side, v.fine.identity_flag);
  row.set_flag("iteration_cap_hit_" + side, v.fine.iteration_cap_hit);
  row.set_flag("coarse_accepted_" + side, v.coarse_accepted);
  row.set("coarse_turn_" + side + "_deg", v.coarse_turn_deg);
  row.set("keypoints_" + side, std::to_string(v.keypoints_source));
  const model::ViewQuality q = model::view_quality(v);
  if (q.registered) {
    row.set("overlap_" + side + "_pct", q.overlap_pct);
    row.set("turn_" + side + "_deg", q.turn_deg);
    row.set("axis_tilt_" + side + "_deg", q.axis_tilt_deg);
    row.set("estimate_" + side, reports::format_estimate(v.T_frontal_lateral));
  }
  row.set("time_registration_" + side + "_ms", v.time_ms);
  row.set("time_fine_" + side + "_ms", v.fine.time_ms);
}

// The model's surface (schema 5): made, measured against the reference when there is one; a
// model that cannot be meshed leaves the columns empty and says why in the notes.
std::string set_mesh(ResultRow& row, const model::Reconstruction& r,
                     const model::ReferenceScan* reference, const model::FrontalShare* share) {
  surface::SurfaceStats st;
  io::Mesh mesh;
  try {
    mesh = surface::reconstruct_surface(r.model.points, surface::SurfaceOptions{}, &st);
  } catch (const std::invalid_argument& e) {
    return std::string("no mesh: ") + e.what();
  }
  row.set("mesh_triangles", std::to_string(st.triangles));
  row.set("mesh_area_mm2", st.area_mm2);
  row.set("mesh_holes", std::to_string(st.holes));
  row.set("mesh_hole_area_mm2", st.hole_area_mm2);
  row.set("time_mesh_ms", st.time_ms);
  if (!reference || mesh.faces.empty()) return "";
  const eval::Comparison c =
      model::compare_mesh_with_reference(*reference, mesh, r.views[1].depth_frame_id, share);
  row.set("mean_mesh_to_ref_mm", c.model_to_reference.stats.mean);
  if (c.model_to_reference_inside)
    row.set("mean_mesh_to_ref_footprint_mm", c.model_to_reference_inside->mean);
  row.set("mean_ref_to_mesh_mm", c.reference_to_model.stats.mean);
  row.set("hausdorff_mesh_mm", c.hausdorff_mm);
  if (!reference->breasts) return "";
  const auto t0 = Clock::now();
  try {
    const std::int64_t frame = r.views[1].depth_frame_id;
    const std::vector<Eigen::Vector3f> placed =
        model::place_in_reference(*reference, mesh.vertices, frame, share);
    // The nipples among the model's points: the mesh's voxels and smoothing flatten them.
    const std::vector<Eigen::Vector3f> points =
        model::place_in_reference(*reference, r.model.points, frame, share);
    set_clinical(row, model::measure_breasts(placed, mesh.faces, *reference->breasts, &points),
                 *reference->breasts, "");
  } catch (const std::invalid_argument& e) {
    return std::string("no clinical measures: ") + e.what();
  }
  row.set("time_clinical_ms", ms_since(t0));
  return "";
}

// The model's colours (scenario `color_transfer: true`; docs/color.md): scored against the
// reference's vertex colours as the Kinect gave them, corrected with the HD photos (r.model's
// colours change: the mesh and the saved model take the corrected ones), scored again; with
// `color_interpolation: true` the lateral views first take the frontal one's colours. A patient
// without HD photos or coloured reference leaves the columns empty and says why in the notes.
std::string set_color(ResultRow& row, const io::Patient& patient, model::Reconstruction& r,
                      const model::ReferenceScan& reference, const model::FrontalShare* share,
                      bool interpolate) {
  const auto t0 = Clock::now();
  try {
    if (r.model.rgb.size() != r.model.points.size())
      throw std::invalid_argument("the model has no colours");
    const model::ColorScorer scorer(reference, r, share);
    const model::ColorScore raw = scorer.score(r.model.rgb);
    std::optional<model::Nipples> nipples;
    if (interpolate) {
      if (!reference.breasts)
        throw std::invalid_argument(
            "color_interpolation needs ground_truth/breasts.yaml's nipples");
      nipples = nipples_in_model_frame(reference, r, share);
    }
    const model::ColorCorrection done =
        model::correct_model_colors(patient, r, nipples ? &*nipples : nullptr);
    const model::ColorScore after = scorer.score(r.model.rgb);
    row.set("color_de00_raw_mean", raw.mean_de00);
    row.set("color_de00_raw_p95", raw.p95_de00);
    row.set("color_seam_raw_de00", raw.seam_de00);
    row.set("color_uncolored_pct", raw.uncolored_pct);
    row.set("color_de00_mean", after.mean_de00);
    row.set("color_de00_p95", after.p95_de00);
    row.set("color_seam_de00", after.seam_de00);
    row.set("color_points", std::to_string(after.points));
    if (interpolate) {
      row.set("color_from_frontal_points", std::to_string(done.from_frontal));
      row.set("color_interpolated_points", std::to_string(done.interpolated));
    }
  } catch (const std::exception& e) {
    return std::string("no colour transfer: ") + e.what();
  }
  row.set("time_color_ms", ms_since(t0));
  return "";
}

void set_comparison(ResultRow& row, const eval::Comparison& c) {
  for (const auto& [dir, side] :
       {std::pair<std::string, const eval::OneSided*>{"ref_to_model", &c.reference_to_model},
        {"model_to_ref", &c.model_to_reference}}) {
    row.set("mean_" + dir + "_mm", side->stats.mean);
    row.set("median_" + dir + "_mm", side->stats.median);
    row.set("rms_" + dir + "_mm", side->stats.rms);
    row.set("p95_" + dir + "_mm", side->stats.p95);
    row.set("hausdorff_" + dir + "_mm", side->stats.max);
  }
  row.set("hausdorff_mm", c.hausdorff_mm);
  if (const auto& in = c.model_to_reference_inside; in && in->count > 0) {
    row.set("mean_model_to_ref_footprint_mm", in->mean);
    row.set("median_model_to_ref_footprint_mm", in->median);
    row.set("p95_model_to_ref_footprint_mm", in->p95);
    row.set("hausdorff_model_to_ref_footprint_mm", in->max);
  }
  row.set("footprint_model_points_pct", c.inside_share_pct);
  for (const auto& s : c.scores) {
    const std::string tau = fmt::format("{:g}mm", s.tau_mm);
    row.set("precision_" + tau + "_pct", s.precision_pct);
    row.set("recall_" + tau + "_pct", s.recall_pct);
    row.set("fscore_" + tau + "_pct", s.fscore_pct);
  }
}

std::string set_measures(reports::ResultRow& row, const io::Patient& patient,
                         model::Reconstruction& r, const model::ReferenceScan* reference,
                         const model::FrontalShare* share, const scenarios::Scenario& sc, bool mesh,
                         double share_ms) {
  const auto t_eval = Clock::now();
  // A placement that missed its bound measures nothing against the reference: the row says why,
  // and its distances, surface distances, clinical and colour columns stay empty.
  const bool placed = !(share && share->failed());
  if (!placed) reference = nullptr;
  if (share) {
    row.set("reference_alignment", share->alignment);
    if (share->alignment != model::kAlignmentGiven)
      row.set("reference_alignment_median_mm", share->alignment_median_mm);
  }
  const bool has_model = r.model.size() > 0;
  if (reference && has_model)
    set_comparison(
        row, model::compare_with_reference(*reference, r.model, r.views[1].depth_frame_id, share));
  row.set("time_evaluation_ms", ms_since(t_eval) + share_ms);
  std::string color_note, mesh_note;
  if (sc.color_transfer && has_model && reference)
    color_note = set_color(row, patient, r, *reference, share, sc.color_interpolation);
  if (mesh && has_model) mesh_note = set_mesh(row, r, reference, share);
  const model::Verdict verdict = model::assess(r, model::QualityBounds{});
  row.set_flag("suspect", verdict.suspect);
  row.set("suspect_reasons", verdict.text());
  std::string notes = placed ? "" : share->failure;
  for (const std::string* n : {&mesh_note, &color_note})
    if (!n->empty()) notes += (notes.empty() ? "" : "; ") + *n;
  return notes;
}

}  // namespace tb::sweep::detail
