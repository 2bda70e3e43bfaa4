// Every registered method recovers a known rigid motion of a curved surface; the registry and
// the result flags behave.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <iostream>

#include "eval/transform_error.hpp"
#include "pipeline/registration/method.hpp"
#include "pipeline/registration/scoring.hpp"
#include "pipeline/registration/view_registration.hpp"
#include "tests/support/torso_cloud.hpp"

namespace tb::reg {
namespace {

using tb::testing::phantom_torso_front;

cloud::ViewCloud surface() { return phantom_torso_front(); }

Eigen::Matrix4d motion(double deg, const Eigen::Vector3d& axis, const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = t;
  return T;
}

cloud::ViewCloud moved(const cloud::ViewCloud& c, const Eigen::Matrix4d& T) {
  return tb::testing::moved_cloud(c, T);
}

class EveryMethod : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryMethod, RecoversAKnownMotionOfACurvedSurface) {
  const cloud::ViewCloud target = surface();
  // The source is the target moved by T_source_target: 4° about a tilted axis through the
  // torso's centroid, and 6.9 mm.
  const Eigen::Matrix4d T_source_target = tb::testing::known_torso_motion();
  const cloud::ViewCloud source = moved(target, T_source_target);
  const Eigen::Matrix4d T_true = T_source_target.inverse();
  const auto method = make_method(GetParam(), MethodConfig{});
  const RegistrationResult r = method->align(source, target, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(r.ok()) << r.message;
  std::cerr << GetParam() << ": " << r.reason << " after " << r.iterations << " iterations, "
            << r.time_ms << " ms\n";
  const eval::TransformError e = eval::transform_error(r.T_target_source, T_true);
  // Same points, no noise: every method must land within 0.1° and 0.5 mm (the default profile
  // stops on a 0.01 mm step); the fitness is then near zero.
  EXPECT_LT(e.rotation_deg, 0.1) << GetParam();
  EXPECT_LT(e.translation_mm, 0.5) << GetParam();
  RegistrationResult scored = r;  // as register_lateral scores every method's result
  score_result(source, target, kScoreDistanceMm, scored);
  EXPECT_LT(scored.inlier_rms_mm, 0.5) << GetParam();
  EXPECT_GT(r.iterations, 0);
  EXPECT_FALSE(r.identity_flag);
  EXPECT_FALSE(r.reason.empty());
}

TEST_P(EveryMethod, EitherNeighbourSearchGivesTheSameRegistration) {
  // nanoflann and PCL's FLANN tree are both exact k-d trees: on a view with a partial
  // overlap (the source cut to 70 % of the target's rows) they find the same neighbours up to
  // float ties, so the two runs land within 0.01° and 0.05 mm of each other (GICP's BFGS and the
  // normals' sums may take the ties a different way).
  const cloud::ViewCloud target = surface();
  cloud::ViewCloud source = moved(target, tb::testing::known_torso_motion());
  source.points.resize(source.points.size() * 7 / 10);
  MethodConfig flann, nano;
  flann.overrides["nanoflann_search"] = 0;
  nano.overrides["nanoflann_search"] = 1;
  const RegistrationResult a =
      make_method(GetParam(), flann)->align(source, target, Eigen::Matrix4d::Identity());
  const RegistrationResult b =
      make_method(GetParam(), nano)->align(source, target, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  const eval::TransformError d = eval::transform_error(a.T_target_source, b.T_target_source);
  EXPECT_LT(d.rotation_deg, 0.01) << GetParam();
  EXPECT_LT(d.translation_mm, 0.05) << GetParam();
}

TEST_P(EveryMethod, TheTimeCapEndsARunInsideItsIterationsWithThatIterationsEstimate) {
  // No stop criterion can fire (every epsilon 0) and 10 ms cannot hold 2000 iterations: the
  // cap ends the run inside PCL's loop, and the estimate returned is the one of the iteration it
  // stopped at, i.e. what a run capped at that many iterations gives.
  const cloud::ViewCloud target = surface();
  const cloud::ViewCloud source = moved(target, tb::testing::known_torso_motion());
  MethodConfig endless;
  endless.overrides = {
      {"transformation_epsilon_mm2", 0.0}, {"rotation_epsilon_deg", 0.0}, {"fitness_epsilon", 0.0},
      {"max_iterations", 2000.0},          {"time_cap_s", 0.01},          {"source_stride", 1.0}};
  const RegistrationResult capped =
      make_method(GetParam(), endless)->align(source, target, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(capped.ok()) << capped.message;
  EXPECT_EQ(capped.reason, "time_cap");
  ASSERT_GE(capped.iterations, 1);
  ASSERT_LT(capped.iterations, 2000);
  EXPECT_FALSE(capped.iteration_cap_hit);
  MethodConfig counted = endless;
  counted.overrides["time_cap_s"] = 1e6;
  counted.overrides["max_iterations"] = capped.iterations;
  const RegistrationResult same =
      make_method(GetParam(), counted)->align(source, target, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(same.ok()) << same.message;
  EXPECT_EQ(same.iterations, capped.iterations);
  // Recovered from the moved points (float) by Umeyama: equal to ~1e-5 mm and ~1e-6 deg.
  const eval::TransformError d =
      eval::transform_error(capped.T_target_source, same.T_target_source);
  EXPECT_LT(d.rotation_deg, 1e-4) << GetParam();
  EXPECT_LT(d.translation_mm, 1e-3) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Registry, EveryMethod,
                         ::testing::Values("M1", "M2", "M3", "M4", "M5", "SYM"));

TEST(Registry, NamesParametersAndErrors) {
  ASSERT_GE(registered_methods().size(), 5u);
  EXPECT_EQ(registered_methods()[0].name, "M1");
  EXPECT_THROW(make_method("M9", MethodConfig{}), std::invalid_argument);
  MethodConfig bad;
  bad.overrides["max_iteration"] = 3;  // misspelt: an error naming it, never silently ignored
  try {
    make_method("M1", bad);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_iteration"), std::string::npos);
  }
  MethodConfig thesis;
  thesis.profile = "thesis";
  const Params p(method_info("M3").params, thesis);
  EXPECT_DOUBLE_EQ(p.get("max_iterations"), 1e6);
  EXPECT_DOUBLE_EQ(p.get("transformation_epsilon_mm2"), 1e-25);
  EXPECT_DOUBLE_EQ(p.get("fitness_epsilon"), 1e-9);
  MethodConfig unknown;
  unknown.profile = "fast";
  EXPECT_THROW(make_method("M1", unknown), std::invalid_argument);
}

// The coarse stage keeps its input, and says so (coarse_accepted false), when its result does
// not bring the lateral view nearer the frontal half than the pre-alignment did, or turns it by
// more than max_coarse_turn_deg; from a start 6 deg off it is accepted and moves towards the
// truth.
TEST(CoarseStage, KeepsItsInputWhenItCannotImproveOnIt) {
  const cloud::ViewCloud frontal = surface();
  const cloud::ViewCloud lateral = frontal_half(frontal, true);
  CoarseParams p;
  PreAlignment exact;
  exact.positive_half = true;  // T the identity: the lateral view is the half itself
  const CoarseStart same = coarse_register(lateral, frontal, p, exact);
  ASSERT_TRUE(same.ok);
  EXPECT_FALSE(same.registration.coarse_accepted);
  EXPECT_EQ(same.T_coarse, exact.T);
  // 6 deg about the vertical through the half's centroid.
  PreAlignment off = exact;
  const Eigen::Vector3d c = lateral.centroid().cast<double>();
  const Eigen::Matrix4d turn = motion(6.0, Eigen::Vector3d::UnitY(), Eigen::Vector3d::Zero());
  Eigen::Matrix4d to_c = Eigen::Matrix4d::Identity(), from_c = Eigen::Matrix4d::Identity();
  to_c.topRightCorner<3, 1>() = -c;
  from_c.topRightCorner<3, 1>() = c;
  off.T = from_c * turn * to_c;
  const CoarseStart moved_start = coarse_register(lateral, frontal, p, off);
  ASSERT_TRUE(moved_start.ok);
  EXPECT_TRUE(moved_start.registration.coarse_accepted);
  EXPECT_LT(eval::transform_error(moved_start.T_coarse, exact.T).rotation_deg, 6.0);
  // The same start with no turn allowed: the coarse result is refused and the start kept.
  p.max_coarse_turn_deg = 0.0;
  const CoarseStart refused = coarse_register(lateral, frontal, p, off);
  EXPECT_FALSE(refused.registration.coarse_accepted);
  EXPECT_EQ(refused.T_coarse, off.T);
  EXPECT_GT(refused.registration.coarse_turn_deg, 0.0);
  // The stage's own measure of what it keeps (best_of_pre_rotations compares starts by it): zero
  // on the half itself, larger 6 deg off, and no larger once the accepted result moved closer.
  EXPECT_LT(same.fit_rms_mm, 1e-3);
  EXPECT_GT(refused.fit_rms_mm, same.fit_rms_mm + 1.0);
  EXPECT_LE(moved_start.fit_rms_mm, refused.fit_rms_mm);
}

// Each lateral view is pre-rotated by its own angle (a pose's yaw estimate): the left view by
// -32 deg towards the +x half, the right by +41 deg towards the -x half (LeftAtPositiveX), about
// the vertical, each view's centroid onto its half's.
TEST(PreAlignment, EachViewTurnsByItsOwnAngle) {
  const cloud::ViewCloud frontal = surface();
  const cloud::ViewCloud left = frontal_half(frontal, true), right = frontal_half(frontal, false);
  const auto pre = choose_pre_alignments(left, right, frontal, {32.0, 41.0});
  EXPECT_DOUBLE_EQ(pre[0].rotation_deg, -32.0);
  EXPECT_TRUE(pre[0].positive_half);
  EXPECT_DOUBLE_EQ(pre[1].rotation_deg, 41.0);
  EXPECT_FALSE(pre[1].positive_half);
  for (const auto& [a, deg] : {std::pair{pre[0], 32.0}, std::pair{pre[1], 41.0}}) {
    const Eigen::AngleAxisd aa(Eigen::Matrix3d(a.T.topLeftCorner<3, 3>()));
    EXPECT_NEAR(aa.angle() * 180.0 / M_PI, deg, 1e-9);
    EXPECT_NEAR(std::abs(aa.axis().y()), 1.0, 1e-12);
  }
}

TEST(Flags, IterationCapAndIdentity) {
  const cloud::ViewCloud target = surface();
  const cloud::ViewCloud source = moved(target, motion(4.0, {0, 1, 0}, {6, 0, 0}));
  MethodConfig capped;
  capped.overrides["max_iterations"] = 2;
  const RegistrationResult r =
      make_method("M1", capped)->align(source, target, Eigen::Matrix4d::Identity());
  EXPECT_TRUE(r.iteration_cap_hit);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.reason, "iterations");
  EXPECT_EQ(r.iterations, 2);
  // A source half a metre away: no pair within max_correspondence_mm, PCL hands back the guess
  // unchanged, and the flag says so.
  const RegistrationResult none = make_method("M1", MethodConfig{})
                                      ->align(moved(target, motion(0, {0, 1, 0}, {500, 0, 0})),
                                              target, Eigen::Matrix4d::Identity());
  EXPECT_TRUE(none.identity_flag) << none.reason << " " << none.message;
  EXPECT_FALSE(none.converged);
  // Too few points: a failed status, not an exception.
  cloud::ViewCloud two;
  two.points = {{0, 0, 900}, {1, 0, 900}};
  const RegistrationResult f =
      make_method("M3", MethodConfig{})->align(two, target, Eigen::Matrix4d::Identity());
  EXPECT_EQ(f.status, "failed");
  EXPECT_FALSE(f.message.empty());
}

}  // namespace
}  // namespace tb::reg
