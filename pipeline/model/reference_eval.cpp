#include "pipeline/model/reference_eval.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/core.hpp>
#include <optional>
#include <stdexcept>

#include "eval/nearest.hpp"
#include "pipeline/io/camera_model.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/landmarks.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/surface/surface.hpp"

namespace tb::model {
namespace {

constexpr std::size_t kAlignStride = 4;
constexpr std::size_t kRefineSourcePoints = 10000;

const Eigen::Matrix4d* body_pose(const std::vector<io::FrameTruth>& truth, std::int64_t id) {
  for (const auto& row : truth) {
    if (row.frame_id == id) return &row.T_camera_body;
  }
  return nullptr;
}

// The landmarks' pixels back-projected at the median valid depth within 2 px (a pixel on an edge
// or in a hole still finds its surface), and the least-squares rigid motion onto their reference
// points (Umeyama, no scale).
ReferenceScan::LandmarkStart landmark_start(const io::Patient& patient, const io::Landmarks& l,
                                            std::int64_t manual_frontal) {
  const std::filesystem::path& file = patient.paths().landmarks_yaml;
  ReferenceScan::LandmarkStart out;
  out.frame = l.frame.value_or(manual_frontal);
  if (out.frame < 0)
    throw io::DatasetError(file, "has no frame and annotations/poses.yaml no manual frontal pick");
  const std::optional<std::size_t> index = patient.depth_index(out.frame);
  if (!index)
    throw io::DatasetError(file, "frame " + std::to_string(out.frame) + " is no depth frame");
  const cv::Mat depth = patient.read_depth(*index);
  const io::CameraModel camera(patient.calibration().depth);
  const double unit = patient.calibration().depth_unit_mm;
  Eigen::Matrix3Xd from(3, static_cast<Eigen::Index>(l.names.size()));
  Eigen::Matrix3Xd to(3, static_cast<Eigen::Index>(l.names.size()));
  for (std::size_t i = 0; i < l.names.size(); ++i) {
    const int u = static_cast<int>(std::lround(l.pixels[i].x()));
    const int v = static_cast<int>(std::lround(l.pixels[i].y()));
    if (u < 0 || v < 0 || u >= depth.cols || v >= depth.rows) {
      throw io::DatasetError(file, "frontal." + l.names[i] + ": pixel outside the " +
                                       std::to_string(depth.cols) + " x " +
                                       std::to_string(depth.rows) + " depth frame");
    }
    std::vector<std::uint16_t> near;
    for (int y = std::max(0, v - 2); y <= std::min(depth.rows - 1, v + 2); ++y)
      for (int x = std::max(0, u - 2); x <= std::min(depth.cols - 1, u + 2); ++x)
        if (const std::uint16_t d = depth.at<std::uint16_t>(y, x)) near.push_back(d);
    if (near.empty()) {
      throw io::DatasetError(file, "frontal." + l.names[i] + ": no depth within 2 px in frame " +
                                       std::to_string(out.frame));
    }
    std::nth_element(near.begin(), near.begin() + static_cast<long>(near.size() / 2), near.end());
    const double z = near[near.size() / 2] * unit;
    from.col(static_cast<Eigen::Index>(i)) =
        camera.back_project(l.pixels[i].x(), l.pixels[i].y(), z);
    to.col(static_cast<Eigen::Index>(i)) = l.reference[i];
  }
  out.T_reference_camera = Eigen::umeyama(from, to, false);
  double sq = 0.0;
  for (Eigen::Index i = 0; i < from.cols(); ++i)
    sq +=
        ((out.T_reference_camera * from.col(i).homogeneous()).head<3>() - to.col(i)).squaredNorm();
  out.rms_mm = std::sqrt(sq / static_cast<double>(from.cols()));
  return out;
}

}  // namespace

std::optional<ReferenceScan> load_reference(const io::Patient& patient) {
  const auto& paths = patient.paths();
  if (!std::filesystem::exists(paths.reference_ply)) return std::nullopt;
  ReferenceScan ref;
  ref.mesh = io::read_ply(paths.reference_ply);
  ref.transform_given = std::filesystem::exists(paths.T_frontal_reference_txt);
  if (ref.transform_given) {
    const Eigen::Matrix4d T = io::read_transform_txt(paths.T_frontal_reference_txt);
    for (auto& p : ref.mesh.vertices)
      p = (T * p.cast<double>().homogeneous()).head<3>().cast<float>();
  }
  if (std::filesystem::exists(paths.frames_csv)) ref.truth = io::read_frame_truth(paths.frames_csv);
  if (!ref.transform_given || !ref.truth.empty()) {
    // Every kAlignStride-th vertex: a dense scan's shape at a fraction of its normals' cost.
    std::vector<Eigen::Vector3f> sample;
    for (std::size_t i = 0; i < ref.mesh.vertices.size(); i += kAlignStride)
      sample.push_back(ref.mesh.vertices[i]);
    ref.align_target = std::make_shared<const eval::RigidTarget>(std::move(sample));
  }
  ref.mesh.normals.clear();
  if (!ref.mesh.faces.empty()) {  // a mesh: distances to its triangles; a cloud: to its points
    ref.index = std::make_shared<const eval::MeshDistance>(ref.mesh.vertices, ref.mesh.faces);
    ref.footprint = std::make_shared<const eval::MeshFootprint>(ref.mesh.vertices, ref.mesh.faces);
  }
  if (patient.has_pose_annotations()) {
    const io::PoseAnnotations a = patient.read_pose_annotations();
    if (a.manual) ref.frame_id = (*a.manual)[1];
  }
  if (std::filesystem::exists(paths.breasts_yaml)) {
    ref.breasts = read_breasts_truth(paths.breasts_yaml);
    // Written in reference.ply's frame: with the transform, into the mesh's frame as the mesh.
    if (ref.transform_given)
      transform_breasts(*ref.breasts, io::read_transform_txt(paths.T_frontal_reference_txt));
  }
  if (!ref.transform_given && std::filesystem::exists(paths.landmarks_yaml))
    ref.landmarks = landmark_start(patient, io::read_landmarks(paths.landmarks_yaml), ref.frame_id);
  return ref;
}

namespace {

// The body's true motion from the model's frontal frame to the reference's,
// T_cam_body(ref) T_cam_body(model)^-1, when the model was built on another frontal frame than
// the reference's and frames.csv says how the body moved between them.
std::optional<Eigen::Matrix4d> chained_truth(const ReferenceScan& reference,
                                             std::int64_t model_frontal_frame) {
  const Eigen::Matrix4d* T_model = body_pose(reference.truth, model_frontal_frame);
  const Eigen::Matrix4d* T_ref = body_pose(reference.truth, reference.frame_id);
  if (model_frontal_frame == reference.frame_id || !T_model || !T_ref) return std::nullopt;
  return Eigen::Matrix4d(*T_ref * T_model->inverse());
}

// The model's points in the reference's frame by the chained truth; as they are without one.
std::vector<Eigen::Vector3f> in_reference_frame(const ReferenceScan& reference,
                                                std::vector<Eigen::Vector3f> points,
                                                std::int64_t model_frontal_frame) {
  const std::optional<Eigen::Matrix4d> T = chained_truth(reference, model_frontal_frame);
  return T ? eval::transformed(points, *T) : points;
}

// Each point's distance to the reference, and with a footprint whether its closest point lies
// inside it (within kFootprintCropMm).
eval::OneSided to_reference(const ReferenceScan& reference,
                            const std::vector<Eigen::Vector3f>& points, std::vector<char>& inside) {
  const eval::DistanceOptions options;
  inside.clear();
  if (!(reference.index && reference.footprint)) {
    return eval::one_sided_distances(points,
                                     eval::Surface{reference.mesh.vertices, reference.mesh.faces},
                                     options, "model_to_reference");
  }
  eval::OneSided d = eval::one_sided_distances_to_mesh(
      points, *reference.index, *reference.footprint, inside, options, "model_to_reference");
  for (std::size_t k = 0; k < inside.size(); ++k)
    inside[k] = inside[k] && d.distances[k] <= kFootprintCropMm;
  return d;
}

// Each reference vertex's distance to the nearest of `points` (infinite when there are none).
std::vector<double> reference_to(const ReferenceScan& reference,
                                 const std::vector<Eigen::Vector3f>& points) {
  if (points.empty())
    return std::vector<double>(reference.mesh.vertices.size(),
                               std::numeric_limits<double>::infinity());
  const std::vector<Eigen::Vector3i> no_faces;
  return eval::one_sided_distances(reference.mesh.vertices, eval::Surface{points, no_faces},
                                   eval::DistanceOptions{}, "reference_to_model")
      .distances;
}

}  // namespace

namespace {

// The points that lie over the reference when moved by T: within kFootprintCropMm of it. Points
// beyond its edge (a neck, hips or thighs the scan does not cover) would pull the refinement
// off; the footprint's own inside test drops the edge bands too and slides the placement.
std::vector<Eigen::Vector3f> over_reference(const ReferenceScan& reference,
                                            const std::vector<Eigen::Vector3f>& points,
                                            const Eigen::Matrix4d& T) {
  std::vector<char> inside;
  const eval::OneSided d = to_reference(reference, eval::transformed(points, T), inside);
  std::vector<Eigen::Vector3f> out;
  for (std::size_t k = 0; k < points.size(); ++k)
    if (d.distances[k] <= kFootprintCropMm) out.push_back(points[k]);
  return out;
}

// Refines a placement from T0 on the points over the reference at T0, and judges it.
void refine_placement(const ReferenceScan& reference, const std::vector<Eigen::Vector3f>& points,
                      const Eigen::Matrix4d& T0, const eval::AlignOptions& options,
                      FrontalShare& s) {
  const std::vector<Eigen::Vector3f> over = over_reference(reference, points, T0);
  s.over_reference_pct =
      points.empty() ? 0.0 : 100.0 * static_cast<double>(over.size()) / points.size();
  s.T_reference_model = T0;
  const std::string how = s.alignment;
  if (s.over_reference_pct < kPlacementMinOverPct || over.size() < 3) {
    s.alignment = kAlignmentFailed;
    s.failure = fmt::format(
        "reference placement ({}) failed: only {:.0f}% of the frontal view lies over the "
        "reference (at least {:g}% needed)",
        how, s.over_reference_pct, kPlacementMinOverPct);
    return;
  }
  const eval::AlignResult a = eval::align_rigid(over, *reference.align_target, T0, options);
  s.T_reference_model = a.T_target_source;
  s.alignment_median_mm = a.median_mm;
  if (!(a.median_mm <= kPlacementMaxMedianMm)) {
    s.alignment = kAlignmentFailed;
    s.failure = fmt::format(
        "reference placement ({}) failed: the frontal view's median distance to the reference "
        "after it is {:.1f} mm (bound {:g} mm, over {:.0f}% of the view)",
        how, a.median_mm, kPlacementMaxMedianMm, s.over_reference_pct);
  }
}

}  // namespace

FrontalShare share_frontal(const ReferenceScan& reference, const cloud::ViewCloud& frontal_wpc,
                           std::int64_t frontal_frame) {
  FrontalShare s;
  s.frame = frontal_frame;
  s.points = frontal_wpc.points;
  if (reference.aligned()) {
    if (frontal_wpc.points.empty())
      throw std::invalid_argument(
          "the reference has no T_frontal_reference.txt and the frontal view is empty: nothing "
          "to align it to");
    // The landmarks' frame shares the camera; another frontal frame starts a few degrees of turn
    // off, well inside the ICP's reach. From scratch the whole view is aligned first, then
    // refined on what lies over the reference.
    const Eigen::Matrix4d T0 =
        reference.landmarks
            ? reference.landmarks->T_reference_camera
            : eval::align_by_principal_axes(frontal_wpc.points, *reference.align_target)
                  .T_target_source;
    s.alignment = reference.landmarks ? kAlignmentLandmarksIcp : kAlignmentIcp;
    refine_placement(reference, frontal_wpc.points, T0, eval::AlignOptions{}, s);
  } else if (const std::optional<Eigen::Matrix4d> T0 = chained_truth(reference, frontal_frame);
             T0 && reference.align_target && !frontal_wpc.points.empty()) {
    // From the true motion the ICP only takes up breathing and arm motion: a fifth of the points
    // the alignment from scratch ends with suffice (docs/metrics.md).
    eval::AlignOptions refine;
    refine.max_source_points = kRefineSourcePoints;
    s.alignment = kAlignmentGivenIcp;
    refine_placement(reference, frontal_wpc.points, *T0, refine, s);
  } else {
    s.T_reference_model =
        chained_truth(reference, frontal_frame).value_or(Eigen::Matrix4d::Identity());
  }
  if (s.failed()) return s;
  const std::vector<Eigen::Vector3f> moved =
      s.alignment == kAlignmentGiven
          ? in_reference_frame(reference, frontal_wpc.points, frontal_frame)
          : eval::transformed(frontal_wpc.points, s.T_reference_model);
  s.model_to_reference = to_reference(reference, moved, s.inside).distances;
  s.reference_to_frontal = reference_to(reference, moved);
  return s;
}

eval::Comparison compare_with_reference(const ReferenceScan& reference,
                                        const cloud::ViewCloud& model,
                                        std::int64_t model_frontal_frame,
                                        const FrontalShare* share) {
  if (model.points.empty())
    throw std::invalid_argument("reference_to_model: the target surface is empty");
  const eval::DistanceOptions options;
  const bool shared = share && share->frame == model_frontal_frame &&
                      share->points.size() <= model.points.size() &&
                      std::equal(share->points.begin(), share->points.end(), model.points.begin());
  if (reference.aligned() && !shared) {
    throw std::invalid_argument(
        "the reference has no T_frontal_reference.txt: it is aligned to the model's frontal view, "
        "which the model does not start with");
  }
  const std::size_t skip = shared ? share->points.size() : 0;
  std::vector<Eigen::Vector3f> unshared(model.points.begin() + static_cast<std::ptrdiff_t>(skip),
                                        model.points.end());
  const std::vector<Eigen::Vector3f> moved =
      place_in_reference(reference, std::move(unshared), model_frontal_frame, share);
  eval::Comparison c;
  std::vector<char> inside;
  eval::OneSided rest = to_reference(reference, moved, inside);
  std::vector<double> ref_to_model;
  if (!shared) {
    ref_to_model = reference_to(reference, moved);
  } else {
    // Each reference vertex's nearest lateral point matters only when it is nearer than the
    // nearest frontal one: the search starts from that distance and prunes everything beyond.
    ref_to_model = share->reference_to_frontal;
    if (!moved.empty()) {
      const eval::NearestNeighbors lateral(moved);
      const auto& verts = reference.mesh.vertices;
      const auto n = static_cast<long>(verts.size());
#pragma omp parallel for schedule(static, 256)
      for (long i = 0; i < n; ++i) {
        const auto v = static_cast<std::size_t>(i);
        const double d = ref_to_model[v];
        // A hair above, so that a float rounding of the bound cannot drop an equal point.
        const float bound = std::isfinite(d) ? std::nextafter(static_cast<float>(d * d), INFINITY)
                                             : std::numeric_limits<float>::infinity();
        float sq = 0.0f;
        const std::size_t j = lateral.nearest_within(verts[v], bound, sq);
        if (j == eval::NearestNeighbors::npos) continue;
        // In double, as the whole-model search measures it.
        ref_to_model[v] = std::min(d, (verts[v].cast<double>() - moved[j].cast<double>()).norm());
      }
    }
  }
  if (shared) {
    std::vector<double> d = share->model_to_reference;
    d.insert(d.end(), rest.distances.begin(), rest.distances.end());
    std::vector<char> in = share->inside;
    in.insert(in.end(), inside.begin(), inside.end());
    inside = std::move(in);
    rest = eval::one_sided_from(std::move(d), rest.to_mesh, options, "model_to_reference");
  }
  c.model_to_reference = std::move(rest);
  c.reference_to_model =
      eval::one_sided_from(std::move(ref_to_model), false, options, "reference_to_model");
  if (reference.index && reference.footprint) {
    c.model_to_reference_inside = eval::summarize_where(c.model_to_reference.distances, inside);
    c.inside_share_pct = model.points.empty()
                             ? 0.0
                             : 100.0 * static_cast<double>(c.model_to_reference_inside->count) /
                                   static_cast<double>(model.points.size());
  }
  for (const double tau : eval::kScoreThresholdsMm)
    c.scores.push_back(eval::threshold_score(c.model_to_reference, c.reference_to_model, tau));
  c.hausdorff_mm = std::max(c.reference_to_model.stats.max, c.model_to_reference.stats.max);
  c.chamfer_mm = c.reference_to_model.stats.mean + c.model_to_reference.stats.mean;
  return c;
}

Eigen::Matrix4d reference_placement(const ReferenceScan& reference,
                                    std::int64_t model_frontal_frame, const FrontalShare* share) {
  // A refined placement holds for the frame it was made on.
  const bool refined =
      share && share->alignment != kAlignmentGiven && share->frame == model_frontal_frame;
  if (reference.aligned() && !refined) {
    throw std::invalid_argument(
        "the reference has no T_frontal_reference.txt: a model is placed by its frontal view's "
        "alignment, and none was given for frame " +
        std::to_string(model_frontal_frame));
  }
  if (refined && share->failed()) throw std::invalid_argument(share->failure);
  if (refined) return share->T_reference_model;
  return chained_truth(reference, model_frontal_frame).value_or(Eigen::Matrix4d::Identity());
}

std::vector<Eigen::Vector3f> place_in_reference(const ReferenceScan& reference,
                                                std::vector<Eigen::Vector3f> points,
                                                std::int64_t model_frontal_frame,
                                                const FrontalShare* share) {
  return eval::transformed(points, reference_placement(reference, model_frontal_frame, share));
}

eval::Comparison compare_mesh_with_reference(const ReferenceScan& reference, const io::Mesh& mesh,
                                             std::int64_t model_frontal_frame,
                                             const FrontalShare* share, double sample_spacing_mm) {
  if (mesh.faces.empty())
    throw std::invalid_argument("mesh_to_reference: the mesh has no triangles");
  const std::vector<Eigen::Vector3f> samples = place_in_reference(
      reference, surface::sample_surface(mesh, sample_spacing_mm), model_frontal_frame, share);
  const std::vector<Eigen::Vector3f> vertices =
      place_in_reference(reference, mesh.vertices, model_frontal_frame, share);
  const eval::DistanceOptions options;
  eval::Comparison c;
  std::vector<char> inside;
  c.model_to_reference = to_reference(reference, samples, inside);
  c.reference_to_model = eval::one_sided_distances(
      reference.mesh.vertices, eval::Surface{vertices, mesh.faces}, options, "reference_to_mesh");
  if (reference.index && reference.footprint) {
    c.model_to_reference_inside = eval::summarize_where(c.model_to_reference.distances, inside);
    c.inside_share_pct = 100.0 * static_cast<double>(c.model_to_reference_inside->count) /
                         static_cast<double>(samples.size());
  }
  c.hausdorff_mm = std::max(c.reference_to_model.stats.max, c.model_to_reference.stats.max);
  c.chamfer_mm = c.reference_to_model.stats.mean + c.model_to_reference.stats.mean;
  return c;
}

}  // namespace tb::model
