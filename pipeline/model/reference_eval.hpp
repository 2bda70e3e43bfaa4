#pragma once

// The model against the reference scan (thesis §5.3: the 3dMD model against the Kinect model),
// in both directions, with the Hausdorff distance. The reference is placed into the model's frame
// with the dataset's own transform: T_frontal_reference maps it into the camera frame of the
// manually picked frontal frame; when the model was built on another frontal frame and the
// dataset has ground_truth/frames.csv, the body's true motion between the two frames is chained
// in (T_cam_body(model) T_cam_body(manual)^-1), and the placement refined by the same trimmed
// point-to-plane ICP that aligns a reference without a transform (the body breathes and moves its
// arms between the two frames: the thesis aligned every model to the 3dMD scan by ICP, §5.3, and
// a rigid fit takes up what of that difference a rigid motion can). Without the transform (a real
// scan in its scanner's frame) the reference is aligned to each scenario's frontal view, as the
// thesis did (a coarse placement, then ICP): principal axes and a search over the turn, then that
// ICP (eval::align_by_principal_axes). The rows say which (docs/metrics.md).

#include <memory>
#include <optional>

#include "eval/distances.hpp"
#include "eval/footprint.hpp"
#include "eval/mesh_distance.hpp"
#include "eval/rigid_align.hpp"
#include "pipeline/cloud/point_cloud.hpp"
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/model/clinical.hpp"

namespace tb::model {

struct ReferenceScan {
  io::Mesh mesh;                                    // in the camera frame of `frame_id`
  std::shared_ptr<const eval::MeshDistance> index;  // its triangles prepared once (null: a cloud)
  std::shared_ptr<const eval::MeshFootprint> footprint;  // its boundary (null: a cloud)
  std::int64_t frame_id = -1;         // the manual frontal pick; -1 when the dataset has none
  std::vector<io::FrameTruth> truth;  // frames.csv, when present
  bool transform_given = false;       // T_frontal_reference.txt was there
  // Every 4th vertex, prepared once, for the ICP: without T_frontal_reference.txt (the mesh then
  // stays in its own frame), or with it and frames.csv (a frontal frame other than frame_id).
  std::shared_ptr<const eval::RigidTarget> align_target;
  // No transform: each frontal view is aligned from scratch.
  bool aligned() const { return !transform_given; }
  // With ground_truth/landmarks.yaml (and no transform): the rigid fit of the landmarks'
  // back-projected pixels onto their reference points starts the ICP instead of the principal
  // axes. T_reference_camera maps the landmarks' frame's camera into the scan's frame.
  struct LandmarkStart {
    std::int64_t frame = -1;
    Eigen::Matrix4d T_reference_camera = Eigen::Matrix4d::Identity();
    double rms_mm = 0.0;  // the landmarks' residual after the fit
  };
  std::optional<LandmarkStart> landmarks;
  // ground_truth/breasts.yaml, when present: the clinical measures' truth and bases.
  std::optional<BreastsTruth> breasts;
};

// results.csv's reference_alignment: how the reference was placed in the model's frame.
inline constexpr const char* kAlignmentGiven = "given";  // T_frontal_reference.txt, its frame
// T_frontal_reference.txt carried to another frontal frame by frames.csv, then refined by ICP
inline constexpr const char* kAlignmentGivenIcp = "given_icp";
inline constexpr const char* kAlignmentIcp = "icp";  // aligned to the frontal view from scratch
// no transform, ground_truth/landmarks.yaml: started from the landmarks, then the ICP
inline constexpr const char* kAlignmentLandmarksIcp = "landmarks_icp";
// a refined placement that missed its bound (below): the reference distances are not measured
inline constexpr const char* kAlignmentFailed = "failed";

// A refined placement (given_icp, icp, landmarks_icp) is refined on the frontal points that lie
// over the reference (within kFootprintCropMm of it at the start): a reference that covers only
// the torso does not pull the view's neck, hips and thighs onto itself. It is trusted when those
// points end within this median distance of the reference and cover at least kPlacementMinOverPct
// of the frontal view; else the patient's distances fail with the reason (docs/metrics.md). The
// bound sits above the median residual that sensor noise and breathing leave on a right placement
// (Kinect v1 at ~1 m: sigma 1.5-3 mm, median |residual| about two thirds of it).
inline constexpr double kPlacementMaxMedianMm = 3.0;
inline constexpr double kPlacementMinOverPct = 20.0;

// Model->reference "inside the footprint" (results.csv *_model_to_ref_footprint_mm,
// docs/metrics.md) keeps the model points whose closest reference point is not on the reference's
// boundary and lies within this distance: the arms beside the torso project onto the scan's sides,
// not past its edge. 20 mm is the default profile's correspondence limit: farther points are no
// pair of a registration either.
inline constexpr double kFootprintCropMm = 20.0;

// nullopt when the patient has no reference.ply. Throws the loader's error naming the file when
// it, T_frontal_reference.txt or landmarks.yaml is unreadable, or a landmark's pixel has no depth
// (within 2 px) in its frame.
std::optional<ReferenceScan> load_reference(const io::Patient& patient);

// The frontal view's part of the comparison, the same for every method of a patient and
// scenario: a model is wPC_F followed by the lateral views' parts (register_and_merge), so the
// distances of wPC_F's points to the reference and of each reference vertex to the nearest wPC_F
// point are measured once.
struct FrontalShare {
  std::int64_t frame = -1;                 // the frontal depth frame
  std::vector<Eigen::Vector3f> points;     // wPC_F, in the model's frame (the check of the prefix)
  std::vector<double> model_to_reference;  // per wPC_F point
  std::vector<char> inside;                // per wPC_F point (a mesh with a footprint)
  std::vector<double> reference_to_frontal;  // per reference vertex; infinite without wPC_F
  // How the model's frame maps into the reference's: kAlignmentGiven, or kAlignmentGivenIcp /
  // kAlignmentIcp with the alignment (T_reference_model) and the frontal view's median distance
  // to the reference after it.
  std::string alignment = kAlignmentGiven;
  Eigen::Matrix4d T_reference_model = Eigen::Matrix4d::Identity();
  double alignment_median_mm = 0.0;
  double over_reference_pct = 100.0;  // the frontal points the refinement used, of all
  // kAlignmentFailed: how it was tried and why it is not trusted (one line).
  std::string failure;
  bool failed() const { return alignment == kAlignmentFailed; }
};
// A failed placement (failed()) has no distances: compare_with_reference and
// reference_placement then throw with its failure.
FrontalShare share_frontal(const ReferenceScan& reference, const cloud::ViewCloud& frontal_wpc,
                           std::int64_t frontal_frame);

// `model` lives in the camera frame of depth frame `model_frontal_frame`. The model is moved into
// the reference's frame (distances do not change under a rigid motion), so the reference's
// search structure is built once per patient. With `share` (its frame the model's, its points
// the model's first ones) only the rest of the model is measured: the model-to-reference
// distances come out identical, the reference-to-model ones as the smaller of the frontal and the
// lateral nearest distance (equal to a search over the whole model up to float ties, ~1e-6 mm).
// A reference without its transform needs the share (its alignment): without one, an error.
eval::Comparison compare_with_reference(const ReferenceScan& reference,
                                        const cloud::ViewCloud& model,
                                        std::int64_t model_frontal_frame,
                                        const FrontalShare* share = nullptr);

// The rigid transform from a model's frame (the camera frame of `model_frontal_frame`) to the
// reference's, as compare_with_reference places the model; the same throws as below.
Eigen::Matrix4d reference_placement(const ReferenceScan& reference,
                                    std::int64_t model_frontal_frame, const FrontalShare* share);

// Points of a model (in the camera frame of `model_frontal_frame`) in the reference's frame, as
// compare_with_reference places them. Throws std::invalid_argument without the transform and
// without the share's alignment for that frame.
std::vector<Eigen::Vector3f> place_in_reference(const ReferenceScan& reference,
                                                std::vector<Eigen::Vector3f> points,
                                                std::int64_t model_frontal_frame,
                                                const FrontalShare* share);

// A surface made from the model (pipeline/surface), in the model's frame, against the reference,
// placed as compare_with_reference places the model (`share` for its frontal frame's alignment;
// required without the transform). Mesh -> reference is measured from points spread over its
// triangles about every `sample_spacing_mm` (an average over the surface, not its vertices; with
// the footprint as for the cloud), reference -> mesh to its triangles.
eval::Comparison compare_mesh_with_reference(const ReferenceScan& reference, const io::Mesh& mesh,
                                             std::int64_t model_frontal_frame,
                                             const FrontalShare* share,
                                             double sample_spacing_mm = 1.5);

}  // namespace tb::model
