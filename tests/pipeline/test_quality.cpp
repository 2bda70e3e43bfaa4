// The quality flags without truth (pipeline/model/quality.hpp): each rule fires on a constructed
// registration that breaks it and stays quiet on one that does not.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "pipeline/model/quality.hpp"

namespace tb {
namespace {

// A rotation by `deg` about `axis` (camera frame: y points down, the turn's axis).
Eigen::Matrix4d turn(double deg, const Eigen::Vector3d& axis = Eigen::Vector3d::UnitY()) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  return T;
}

// A registered view: converged, 80 % overlap, 2 mm inlier RMS.
model::LateralResult view(const Eigen::Matrix4d& T) {
  model::LateralResult lr;
  lr.registration.T_frontal_lateral = T;
  lr.registration.fine.T_target_source = T;
  lr.registration.fine.reason = "transform";
  lr.registration.fine.overlap_pct = 80.0;
  lr.registration.fine.inlier_rms_mm = 2.0;
  lr.registration.coarse_accepted = true;
  return lr;
}

// The thesis's case: the left view turned -35 deg, the right +32 deg, about the vertical.
model::Reconstruction plausible() {
  model::Reconstruction r;
  r.left = view(turn(-35.0));
  r.right = view(turn(32.0));
  return r;
}

bool has_reason(const model::Verdict& v, const std::string& part) {
  for (const auto& r : v.reasons)
    if (r.find(part) != std::string::npos) return true;
  return false;
}

TEST(Quality, APlausibleReconstructionIsNotSuspect) {
  const model::Verdict v = model::assess(plausible(), model::QualityBounds{});
  EXPECT_FALSE(v.suspect) << v.text();
  const model::ViewQuality q = model::view_quality(plausible().left.registration);
  EXPECT_NEAR(q.turn_deg, 35.0, 1e-9);
  EXPECT_NEAR(q.axis_tilt_deg, 0.0, 1e-6);
  // A camera pitched 8 deg tilts both axes alike: still one turn about one axis.
  model::Reconstruction pitched = plausible();
  const Eigen::Vector3d axis(0.0, std::cos(8.0 * M_PI / 180.0), std::sin(8.0 * M_PI / 180.0));
  pitched.left = view(turn(-35.0, axis));
  pitched.right = view(turn(32.0, axis));
  EXPECT_FALSE(model::assess(pitched, model::QualityBounds{}).suspect);
}

TEST(Quality, ATurnOutsideTheLateralIntervalFires) {
  model::Reconstruction r = plausible();
  r.right = view(turn(85.0));  // a registration that slid side-on, or a pick far out of 20-50 deg
  const model::Verdict v = model::assess(r, model::QualityBounds{});
  EXPECT_TRUE(v.suspect);
  EXPECT_TRUE(has_reason(v, "right: turn 85 deg")) << v.text();
  r.right = view(turn(4.0));  // a "lateral" view that is the frontal one again
  EXPECT_TRUE(has_reason(model::assess(r, model::QualityBounds{}), "right: turn 4 deg"));
}

TEST(Quality, ATiltedAxisAndAxesApartFire) {
  model::Reconstruction r = plausible();
  // 30 deg of the left view's rotation is about the camera's x axis: not a turn.
  r.left = view(turn(
      -35.0, Eigen::Vector3d(std::sin(30.0 * M_PI / 180.0), std::cos(30.0 * M_PI / 180.0), 0.0)));
  const model::Verdict v = model::assess(r, model::QualityBounds{});
  EXPECT_TRUE(has_reason(v, "left: turn axis 30 deg off the vertical")) << v.text();
  EXPECT_TRUE(has_reason(v, "turn axes 30 deg apart")) << v.text();
}

TEST(Quality, LowOverlapHighResidualAndBadEndsFire) {
  model::Reconstruction r = plausible();
  r.left.registration.fine.overlap_pct = 20.0;
  r.right.registration.fine.inlier_rms_mm = 9.0;
  model::Verdict v = model::assess(r, model::QualityBounds{});
  EXPECT_TRUE(has_reason(v, "left: overlap 20%")) << v.text();
  EXPECT_TRUE(has_reason(v, "right: inlier RMS 9.0 mm")) << v.text();
  r = plausible();
  r.left.registration.fine.reason = "no_correspondences";
  EXPECT_TRUE(has_reason(model::assess(r, model::QualityBounds{}), "ended by no_correspondences"));
  r = plausible();
  r.right.registration.fine.status = "failed";
  EXPECT_TRUE(has_reason(model::assess(r, model::QualityBounds{}), "right: not registered"));
}

}  // namespace
}  // namespace tb
