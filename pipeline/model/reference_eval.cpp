#include "pipeline/model/reference_eval.hpp"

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
  for (auto& p : ref.mesh.vertices) p = (T * p.cast<double>().homogeneous()).head<3>().cast<float>();
  ref.mesh.normals.clear();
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
  if (model_frontal_frame == reference.frame_id || !T_model || !T_ref) {
    return eval::compare_surfaces({reference.mesh.vertices, reference.mesh.faces},
                                  {model.points, no_faces}, eval::DistanceOptions{});
  }
  const Eigen::Matrix4d T = *T_model * T_ref->inverse();
  std::vector<Eigen::Vector3f> moved;
  moved.reserve(reference.mesh.vertices.size());
  for (const auto& p : reference.mesh.vertices)
    moved.push_back((T * p.cast<double>().homogeneous()).head<3>().cast<float>());
  return eval::compare_surfaces({moved, reference.mesh.faces}, {model.points, no_faces},
                                eval::DistanceOptions{});
}

}  // namespace tb::model
