#include "pipeline/model/reference_eval.hpp"

#include <algorithm>
#include <filesystem>

#include "pipeline/io/transform_io.hpp"

namespace tb::model {
namespace {

const Eigen::Matrix4d* body_pose(const std::vector<io::FrameTruth>& truth, std::int64_t id) {
  for (const auto& row : truth) {
    if (row.frame_id == id) return &row.T_camera_body;
  }
  return nullptr;
}

}  // namespace

std::optional<ReferenceScan> load_reference(const io::Patient& patient) {
  const auto& paths = patient.paths();
  if (!std::filesystem::exists(paths.reference_ply) ||
      !std::filesystem::exists(paths.T_frontal_reference_txt)) {
    return std::nullopt;
  }
  ReferenceScan ref;
  ref.mesh = io::read_ply(paths.reference_ply);
  const Eigen::Matrix4d T = io::read_transform_txt(paths.T_frontal_reference_txt);
  for (auto& p : ref.mesh.vertices)
    p = (T * p.cast<double>().homogeneous()).head<3>().cast<float>();
  ref.mesh.normals.clear();
  if (!ref.mesh.faces.empty()) {  // a mesh: distances to its triangles; a cloud: to its points
    ref.index = std::make_shared<const eval::MeshDistance>(ref.mesh.vertices, ref.mesh.faces);
    ref.footprint = std::make_shared<const eval::MeshFootprint>(ref.mesh.vertices, ref.mesh.faces);
  }
  if (patient.has_pose_annotations()) {
    const io::PoseAnnotations a = patient.read_pose_annotations();
    if (a.manual) ref.frame_id = (*a.manual)[1];
  }
  if (std::filesystem::exists(paths.frames_csv)) ref.truth = io::read_frame_truth(paths.frames_csv);
  return ref;
}

eval::Comparison compare_with_reference(const ReferenceScan& reference,
                                        const cloud::ViewCloud& model,
                                        std::int64_t model_frontal_frame) {
  const std::vector<Eigen::Vector3i> no_faces;
  const Eigen::Matrix4d* T_model = body_pose(reference.truth, model_frontal_frame);
  const Eigen::Matrix4d* T_ref = body_pose(reference.truth, reference.frame_id);
  std::vector<Eigen::Vector3f> moved;
  const std::vector<Eigen::Vector3f>* points = &model.points;
  if (model_frontal_frame != reference.frame_id && T_model && T_ref) {
    // The model's frame -> the reference's: (T_cam_body(model) T_cam_body(ref)^-1)^-1.
    const Eigen::Matrix4d T = *T_ref * T_model->inverse();
    moved.reserve(model.points.size());
    for (const auto& p : model.points)
      moved.push_back((T * p.cast<double>().homogeneous()).head<3>().cast<float>());
    points = &moved;
  }
  const eval::DistanceOptions options;
  eval::Comparison c;
  c.reference_to_model = eval::one_sided_distances(
      reference.mesh.vertices, eval::Surface{*points, no_faces}, options, "reference_to_model");
  if (reference.index && reference.footprint) {
    std::vector<char> inside;
    c.model_to_reference = eval::one_sided_distances_to_mesh(
        *points, *reference.index, *reference.footprint, inside, options, "model_to_reference");
    for (std::size_t k = 0; k < inside.size(); ++k)
      inside[k] = inside[k] && c.model_to_reference.distances[k] <= kFootprintCropMm;
    c.model_to_reference_inside = eval::summarize_where(c.model_to_reference.distances, inside);
    c.inside_share_pct = points->empty()
                             ? 0.0
                             : 100.0 * static_cast<double>(c.model_to_reference_inside->count) /
                                   static_cast<double>(points->size());
  } else {
    c.model_to_reference = eval::one_sided_distances(
        *points, eval::Surface{reference.mesh.vertices, reference.mesh.faces}, options,
        "model_to_reference");
  }
  for (const double tau : eval::kScoreThresholdsMm)
    c.scores.push_back(eval::threshold_score(c.model_to_reference, c.reference_to_model, tau));
  c.hausdorff_mm = std::max(c.reference_to_model.stats.max, c.model_to_reference.stats.max);
  c.chamfer_mm = c.reference_to_model.stats.mean + c.model_to_reference.stats.mean;
  return c;
}

}  // namespace tb::model
