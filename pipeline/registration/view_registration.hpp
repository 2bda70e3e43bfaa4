#pragma once

// Registration of one lateral view to the frontal view (thesis §4.5): pre-alignment, coarse ICP
// on Delaunay keypoints, fine registration with the chosen method, each lateral view against the
// corresponding half of the frontal view.

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <string>

#include "pipeline/cloud/point_cloud.hpp"
#include "pipeline/registration/method.hpp"

namespace tb::reg {

// Which half of the frontal view each lateral view faces, and so the pre-rotation's direction.
enum class LateralSides {
  // The left view (the patient's left side towards the camera) matches the frontal half at +x:
  // a patient facing an unmirrored camera has her left side on the image's right. It turns
  // towards the frontal view by -pre_rotation about the camera's y axis (pointing down); the
  // right view mirrors it. The thesis's protocol and camera; checked on the synthetic S1 runs.
  LeftAtPositiveX,
  LeftAtNegativeX,  // the same for mirrored images
  // From the clouds alone: each view's side nearer in depth picks its half (see
  // choose_pre_alignments). For recordings of unknown convention; weak at large yaw, where the
  // visible surface of a turned torso is a dome with no clear depth slope.
  Geometry,
};

struct CoarseParams {
  // Pre-rotation about the vertical axis through the lateral cloud's centroid (thesis: 25°, "the
  // average rotation difference between lateral and frontal poses"), then the lateral centroid
  // onto the centroid of the frontal half (the previous framework's centre-of-mass pre-alignment).
  double pre_rotation_deg = 25.0;
  // With automatic poses whose rule estimates each frame's yaw (pose.lateral_rule yaw,
  // level_yaw), each lateral view is pre-rotated by its own pose's yaw estimate instead: the
  // intervals span 30 deg, so a fixed 25 deg can leave 25 deg for the ICPs. Off by default: the
  // estimate's bias depends on the arms (docs/tuning.md).
  bool pre_rotation_from_yaw = false;
  // With a yaw estimate: the coarse stage runs from both pre-rotations (pre_rotation_deg and the
  // estimate) and keeps the start whose coarse result fits the frontal half better by its own
  // measure (the capped nearest-neighbour RMS of the whole lateral cloud).
  bool best_of_pre_rotations = false;
  // Coarse ICP on the keypoints: point-to-point (M1) with a wide correspondence limit, as the
  // pre-alignment can be several centimetres off.
  std::string method = "M1";
  double max_correspondence_mm = 100.0;
  bool keypoints = true;  // false: coarse ICP on the whole clouds
  // The coarse result is rejected when it turns the view by more than this away from the
  // pre-alignment: the pre-rotation (25°) and the lateral poses (20-50° from frontal) leave at most
  // ~30° to correct, and on the filtered clouds of S3/S4 the sparse hull keypoints can let ICP
  // slide far beyond it while its capped RMS still "improves" (docs/tuning.md, "Choices the code
  // cites").
  double max_coarse_turn_deg = 30.0;
  LateralSides sides = LateralSides::LeftAtPositiveX;

  void validate() const;
};

struct ViewRegistration {
  double pre_rotation_deg = 0.0;        // signed: the direction that faced the frontal view
  bool frontal_half_positive_x = true;  // which half of the frontal view it was matched against
  Eigen::Matrix4d T_pre = Eigen::Matrix4d::Identity();  // pre-alignment, T_frontal_lateral
  std::size_t keypoints_source = 0, keypoints_target = 0;
  RegistrationResult coarse, fine;
  bool coarse_accepted = false;  // the coarse result improved on the pre-alignment and was used
  double coarse_turn_deg = 0.0;  // the coarse result's rotation relative to the pre-alignment
  Eigen::Matrix4d T_frontal_lateral = Eigen::Matrix4d::Identity();  // the final estimate (= fine's)
  double time_ms = 0.0;                                             // pre-alignment + coarse + fine
};

// A pre-alignment candidate: the pre-rotation's sign and the frontal half.
struct PreAlignment {
  double rotation_deg = 0.0;
  bool positive_half = true;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();  // T_frontal_lateral
  double rms_mm = 0.0;  // nearest-neighbour RMS (each distance capped at 50 mm) to that half
};

// The four candidates (±pre_rotation_deg, either half) for one lateral view.
std::array<PreAlignment, 4> pre_alignments(const cloud::ViewCloud& lateral,
                                           const cloud::ViewCloud& frontal,
                                           double pre_rotation_deg);

// The pre-alignment of each lateral view, {left, right}, pre-rotated by pre_rotation_deg's
// {left, right} magnitudes. With LateralSides::Geometry: each
// lateral view's side turned towards the camera is nearer in depth, so that side's half of the
// frontal view is its match and the pre-rotation turns that side away; when both views point
// the same way, of the joint choices with opposite halves and directions the one with the
// smaller summed nearest-neighbour RMS is taken.
std::array<PreAlignment, 2> choose_pre_alignments(
    const cloud::ViewCloud& left, const cloud::ViewCloud& right, const cloud::ViewCloud& frontal,
    const std::array<double, 2>& pre_rotation_deg,
    LateralSides sides = LateralSides::LeftAtPositiveX);

// The pre-alignment and the coarse stage of register_lateral: the fine method starts from
// T_coarse against `half` (the frontal half facing the lateral view). ok is false, and the
// registration's status says why, when a cloud has fewer than 3 points.
struct CoarseStart {
  ViewRegistration registration;  // pre-alignment and coarse fields set
  cloud::ViewCloud half;
  Eigen::Matrix4d T_coarse = Eigen::Matrix4d::Identity();
  // The whole lateral cloud's nearest-neighbour RMS to the half at T_coarse, each distance
  // capped at 50 mm: the stage's own measure of its result.
  double fit_rms_mm = INFINITY;
  bool ok = false;
  double time_ms = 0.0;  // this stage's
};
CoarseStart coarse_register(const cloud::ViewCloud& lateral, const cloud::ViewCloud& frontal,
                            const CoarseParams& params, const PreAlignment& pre);

// `lateral` and `frontal` are the rPC clouds, each in its own depth camera frame; `pre` the
// lateral view's pre-alignment.
ViewRegistration register_lateral(const cloud::ViewCloud& lateral, const cloud::ViewCloud& frontal,
                                  const Method& fine, const CoarseParams& params,
                                  const PreAlignment& pre);
// register_lateral's fine stage from a coarse start, which does not depend on the fine method:
// a caller that registers the views with several methods computes the start once. The result's
// time_ms counts the start's time too.
ViewRegistration register_lateral_from(const CoarseStart& start, const cloud::ViewCloud& lateral,
                                       const Method& fine);

// The frontal points on one side of its mean x.
cloud::ViewCloud frontal_half(const cloud::ViewCloud& frontal, bool positive_x);

cloud::ViewCloud transformed(const cloud::ViewCloud& c, const Eigen::Matrix4d& T);

}  // namespace tb::reg
