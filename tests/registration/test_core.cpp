// The registration core's parts on analytic data: every residual recovers a known motion, the
// kernels weigh as their formulas say and keep planted outliers out, each termination criterion
// ends the run it should; YAML methods load, and bad files are errors naming file and key.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <random>

#include "eval/nearest.hpp"
#include "eval/transform_error.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/registration/core/icp_core.hpp"
#include "pipeline/registration/core/yaml_methods.hpp"
#include "pipeline/registration/method.hpp"
#include "pipeline/registration/scoring.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/torso_cloud.hpp"

namespace tb::reg {
namespace {

using core::ChainParams;
using core::ChainSpec;
using core::Kernel;
using core::Residual;

const cloud::ViewCloud& target() { return tb::testing::phantom_torso_front(); }

// The source is the target moved by the known motion; the answer is its inverse.
struct Case {
  cloud::ViewCloud source;
  Eigen::Matrix4d T_true;
};
Case known_case() {
  const Eigen::Matrix4d T = tb::testing::known_torso_motion();
  return {tb::testing::moved_cloud(target(), T), T.inverse()};
}

eval::TransformError error_of(const RegistrationResult& r, const Eigen::Matrix4d& T_true) {
  return eval::transform_error(r.T_target_source, T_true);
}

class EveryResidual : public ::testing::TestWithParam<Residual> {};

TEST_P(EveryResidual, RecoversAKnownMotion) {
  const Case c = known_case();
  ChainSpec spec;
  spec.residual = GetParam();
  spec.solver = GetParam() == Residual::PlaneToPlane ? core::Solver::LevenbergMarquardt
                                                     : core::Solver::GaussNewton;
  const RegistrationResult r =
      core::align(spec, ChainParams{}, c.source, target(), Eigen::Matrix4d::Identity());
  ASSERT_TRUE(r.ok()) << r.message;
  const eval::TransformError e = error_of(r, c.T_true);
  // Same points, no noise, every 3rd source point: within 0.05° and 0.3 mm (the stop is a
  // 0.01 mm step or a stalled cost). Point-to-point slides along the surface, so it gets more
  // iterations and the looser bound of the PCL methods' test (0.1°, 0.5 mm).
  const bool p2p = GetParam() == Residual::PointToPoint;
  EXPECT_LT(e.rotation_deg, p2p ? 0.1 : 0.05) << core::to_string(GetParam()) << " " << r.reason;
  EXPECT_LT(e.translation_mm, p2p ? 0.5 : 0.3) << core::to_string(GetParam());
  EXPECT_GT(r.iterations, 0);
  EXPECT_FALSE(r.iteration_cap_hit) << r.iterations;
}

INSTANTIATE_TEST_SUITE_P(Core, EveryResidual,
                         ::testing::Values(Residual::PointToPoint, Residual::PointToPlane,
                                           Residual::Symmetric, Residual::PlaneToPlane));

TEST(Kernels, WeightsAsTheirFormulas) {
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::None, 5.0), 1.0);
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::Huber, 0.5), 1.0);
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::Huber, 2.0), 0.5);     // 1 / |u|
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::Cauchy, 1.0), 0.5);    // 1 / (1 + u²)
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::Tukey, 0.5), 0.5625);  // (1 - u²)²
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::Tukey, 1.2), 0.0);
  EXPECT_DOUBLE_EQ(core::kernel_weight(Kernel::GemanMcClure, 1.0), 0.25);  // 1 / (1 + u²)²
  // The cost's derivative is u w(u): check numerically for each kernel at u = 0.7 and 3.
  for (const Kernel k :
       {Kernel::None, Kernel::Huber, Kernel::Cauchy, Kernel::Tukey, Kernel::GemanMcClure}) {
    for (const double u : {0.7, 3.0}) {
      const double h = 1e-6;
      const double d = (core::kernel_cost(k, u + h) - core::kernel_cost(k, u - h)) / (2 * h);
      EXPECT_NEAR(d, u * core::kernel_weight(k, u), 1e-6) << core::to_string(k) << " " << u;
    }
  }
}

TEST(Kernels, TukeyKeepsPlantedOutliersOut) {
  // 10 % of the source points pushed 6-12 mm off the surface, all the same way: plain
  // point-to-plane is pulled by them, Tukey's biweight (scale from the MAD) gives them no weight.
  Case c = known_case();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> off(6.0f, 12.0f);
  for (std::size_t i = 0; i < c.source.points.size(); i += 10) c.source.points[i].z() += off(rng);
  ChainSpec plain, tukey;
  tukey.kernel = Kernel::Tukey;
  const auto e_plain =
      error_of(core::align(plain, {}, c.source, target(), Eigen::Matrix4d::Identity()), c.T_true);
  const auto e_tukey =
      error_of(core::align(tukey, {}, c.source, target(), Eigen::Matrix4d::Identity()), c.T_true);
  // Plain point-to-plane is pulled off by more than 0.3 mm; Tukey stays within 0.05 mm.
  EXPECT_GT(e_plain.translation_mm, 0.3);
  EXPECT_LT(e_tukey.translation_mm, 0.05);
  EXPECT_LT(e_tukey.rotation_deg, 0.01);
}

TEST(Termination, EachCriterionEndsTheRunItShould) {
  const Case c = known_case();
  const ChainSpec spec;
  // The iteration cap.
  ChainParams capped;
  capped.max_iterations = 2;
  capped.cost_relative_change = 0.0;
  RegistrationResult r = core::align(spec, capped, c.source, target(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(r.reason, "iterations");
  EXPECT_EQ(r.iterations, 2);
  EXPECT_TRUE(r.iteration_cap_hit);
  EXPECT_FALSE(r.converged);
  // The time cap: zero seconds ends the run before its first iteration.
  ChainParams no_time;
  no_time.time_cap_s = 0.0;
  r = core::align(spec, no_time, c.source, target(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(r.reason, "time_cap");
  EXPECT_EQ(r.iterations, 0);
  // The step test: from the true answer, the first step is ~0.
  ChainParams steps;
  steps.cost_relative_change = 0.0;
  r = core::align(spec, steps, c.source, target(), c.T_true);
  EXPECT_EQ(r.reason, "transform");
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.iterations, 2);
  // The stalled cost, with the step test off.
  ChainParams cost;
  cost.step_translation_mm = 0.0;
  cost.step_rotation_deg = 0.0;
  r = core::align(spec, cost, c.source, target(), Eigen::Matrix4d::Identity());
  EXPECT_EQ(r.reason, "cost");
  EXPECT_LT(r.iterations, cost.max_iterations);
  // No pairs: the source half a metre away.
  Eigen::Matrix4d far = Eigen::Matrix4d::Identity();
  far(0, 3) = 500.0;
  r = core::align(spec, {}, c.source, target(), far);
  EXPECT_EQ(r.reason, "no_correspondences");
  // ... is a failed run, not a result: its transform is nobody's estimate.
  EXPECT_EQ(r.status, "failed");
  EXPECT_NE(r.message.find("correspondence limit of 20 mm"), std::string::npos) << r.message;
  // Too few points: failed, not an exception.
  cloud::ViewCloud two;
  two.points = {{0, 0, 900}, {1, 0, 900}};
  EXPECT_EQ(core::align(spec, {}, two, target(), far).status, "failed");
}

// A start `degrees` off the known case's answer, about a tilted axis through the source.
Eigen::Matrix4d start_off(const Case& c, double degrees) {
  const Eigen::Vector3d centre = c.source.centroid().cast<double>();
  return c.T_true * tb::testing::motion_about(centre, degrees, Eigen::Vector3d(1, 2, 0.5),
                                              Eigen::Vector3d(10, -5, 5));
}

TEST(Termination, TheCostStopWaitsUntilThePairsHoldStill) {
  // An eager cost stop (it fires unless the cost halves from one iteration to the next) from
  // 35 deg off, each step capped at 10 deg: while the estimate walks in, the pairs change and the
  // cost of one iteration's pairs is not comparable with the last's. Counted over every iteration
  // the stop ends the run far off; counted only over iterations whose pairs held still (at most
  // 5 % changed), the run goes on to the answer.
  const Case c = known_case();
  const ChainSpec spec;
  ChainParams eager;
  eager.cost_window = 1;
  eager.cost_relative_change = 0.5;
  eager.max_step_rotation_deg = 10.0;
  eager.cost_max_pairs_changed = 1.0;
  const RegistrationResult early = core::align(spec, eager, c.source, target(), start_off(c, 35));
  eager.cost_max_pairs_changed = 0.05;
  const RegistrationResult late = core::align(spec, eager, c.source, target(), start_off(c, 35));
  ASSERT_TRUE(late.ok()) << late.message;
  EXPECT_EQ(early.reason, "cost");
  EXPECT_GT(error_of(early, c.T_true).rotation_deg, 5.0) << early.iterations;
  EXPECT_LT(error_of(late, c.T_true).rotation_deg, 0.1) << late.reason << " " << late.iterations;
  EXPECT_GT(late.iterations, early.iterations);
}

TEST(Termination, AStepThatTurnsTooFarIsShortened) {
  // From 45 deg off with each step's turn capped at 10 deg the run needs at least five steps,
  // and still reaches the answer; uncapped, Gauss-Newton takes longer strides.
  const Case c = known_case();
  const ChainSpec spec;
  ChainParams uncapped;
  uncapped.cost_relative_change = 0.0;
  ChainParams capped = uncapped;
  capped.max_step_rotation_deg = 10.0;
  const RegistrationResult r = core::align(spec, capped, c.source, target(), start_off(c, 45));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_LT(error_of(r, c.T_true).rotation_deg, 0.1) << r.reason << " " << r.iterations;
  EXPECT_GE(r.iterations, 5);
  const RegistrationResult wild = core::align(spec, uncapped, c.source, target(), start_off(c, 45));
  EXPECT_LT(wild.iterations, r.iterations);
}

TEST(Basin, TheCoresGicpConvergesFromUpToFortyDegreesOffOnAPartialView) {
  // A lateral-like view: the torso's right part only (a third of its points), moved by the
  // known motion, registered into the whole front from 10-40 deg off the answer. With the cost
  // stop counting every iteration, GICP stopped after 4 iterations (reason cost) from 30 deg and
  // beyond, the failure seen on recordings not made here (issue #34).
  const Eigen::Matrix4d T = tb::testing::known_torso_motion();
  const cloud::ViewCloud& whole = target();
  const float cut = whole.centroid().x() + 60.0f;
  cloud::ViewCloud part;
  for (const auto& q : whole.points)
    if (q.x() > cut) part.points.push_back(q);
  const Case c{tb::testing::moved_cloud(part, T), T.inverse()};
  const auto gicp = make_method("GICP", MethodConfig{});
  for (const double deg : {10.0, 20.0, 25.0, 30.0, 35.0, 40.0}) {
    const RegistrationResult r = gicp->align(c.source, whole, start_off(c, deg));
    ASSERT_TRUE(r.ok()) << r.message;
    const eval::TransformError e = error_of(r, c.T_true);
    EXPECT_LT(e.rotation_deg, 2.0) << deg << " deg: " << r.reason << " after " << r.iterations;
    EXPECT_LT(e.translation_mm, 10.0) << deg;
  }
}

TEST(Basin, AShrinkingCorrespondenceLimitReachesAStartBeyondTheFixedOne) {
  // The lateral-like part of a front, started 10 deg and 80 mm off the answer: no point lies
  // within a fixed 20 mm limit of the front, a failed run (too few pairs). A limit that starts
  // at 150 mm and shrinks by 0.8 a step down to the same 20 mm finds the answer from there.
  // A lateral view and the front overlap only between x = mid + 20 and mid + 100 mm.
  const Eigen::Matrix4d T = tb::testing::known_torso_motion();
  const float mid = target().centroid().x();
  cloud::ViewCloud part, whole;
  for (const auto& q : target().points) {
    if (q.x() > mid + 20.0f) part.points.push_back(q);
    if (q.x() < mid + 100.0f) whole.points.push_back(q);
  }
  const Case c{tb::testing::moved_cloud(part, T), T.inverse()};
  const Eigen::Vector3d centre = c.source.centroid().cast<double>();
  // 80 mm toward the camera, in the front's frame: off the surface, not along it.
  Eigen::Matrix4d toward = Eigen::Matrix4d::Identity();
  toward(2, 3) = -80.0;
  const Eigen::Matrix4d start =
      toward * c.T_true *
      tb::testing::motion_about(centre, 10.0, Eigen::Vector3d(1, 2, 0.5), Eigen::Vector3d::Zero());
  {  // the premise: the nearest pair at the start is beyond the fixed limit
    const eval::NearestNeighbors front(whole.points);
    const Eigen::Matrix3f R = start.topLeftCorner<3, 3>().cast<float>();
    const Eigen::Vector3f t = start.topRightCorner<3, 1>().cast<float>();
    float nearest_d2 = INFINITY;
    for (const auto& q : c.source.points) {
      float d2 = 0.0f;
      front.nearest(R * q + t, d2);
      nearest_d2 = std::min(nearest_d2, d2);
    }
    ASSERT_GT(std::sqrt(nearest_d2), 20.0f);
  }
  ChainSpec spec;
  spec.residual = Residual::PointToPlane;
  spec.kernel = Kernel::Tukey;
  ChainParams fixed;
  fixed.max_correspondence_mm = 20.0;
  fixed.kernel_scale_mm = 0.0;
  fixed.trim_fraction = 0.9;
  fixed.max_step_rotation_deg = 10.0;
  fixed.cost_max_pairs_changed = 0.05;
  ChainParams shrinking = fixed;
  shrinking.max_correspondence_start_mm = 150.0;
  shrinking.correspondence_decay = 0.8;
  const RegistrationResult a = core::align(spec, fixed, c.source, whole, start);
  const RegistrationResult b = core::align(spec, shrinking, c.source, whole, start);
  EXPECT_EQ(a.status, "failed");
  EXPECT_EQ(a.reason, "no_correspondences");
  ASSERT_TRUE(b.ok()) << b.message;
  EXPECT_LT(error_of(b, c.T_true).rotation_deg, 0.05) << b.reason << " after " << b.iterations;
  EXPECT_LT(error_of(b, c.T_true).translation_mm, 0.3);
}

TEST(Rejectors, MutualAndTrimmedStillRecoverTheMotion) {
  const Case c = known_case();
  ChainSpec mutual;
  mutual.mutual = true;
  ChainParams trimmed;
  trimmed.trim_fraction = 0.8;
  trimmed.normal_max_angle_deg = 30.0;
  for (const auto& [spec, params] :
       {std::pair<ChainSpec, ChainParams>{mutual, {}}, {ChainSpec{}, trimmed}}) {
    const auto e = error_of(
        core::align(spec, params, c.source, target(), Eigen::Matrix4d::Identity()), c.T_true);
    EXPECT_LT(e.rotation_deg, 0.05);
    EXPECT_LT(e.translation_mm, 0.3);
  }
}

// A depth frame of a smooth bump in front of a tilted wall (160 x 120 px, f = 200 px), its cloud
// kept with its grid, exactly (no quantisation): what back_project makes of a depth image.
cloud::ViewCloud grid_surface() {
  cloud::ViewCloud c;
  c.grid = {160, 120, 200.0, 200.0, 79.5, 59.5};
  for (int v = 0; v < c.grid.height; ++v) {
    for (int u = 0; u < c.grid.width; ++u) {
      const double du = u - 80.0, dv = v - 60.0;
      const double z =
          900.0 + 0.4 * du - 90.0 * std::exp(-(du * du + dv * dv) / (2.0 * 28.0 * 28.0));
      c.points.emplace_back(static_cast<float>((u - c.grid.cx) / c.grid.fx * z),
                            static_cast<float>((v - c.grid.cy) / c.grid.fy * z),
                            static_cast<float>(z));
      c.pixels.push_back(v * c.grid.width + u);
    }
  }
  return c;
}

TEST(ProjectiveAssociation, GridNormalsOfAPlaneAreItsNormal) {
  // z = 1000 + 0.5 x seen by a pinhole: the normal is (0.5, 0, -1) / |.| (towards the camera).
  cloud::ViewCloud c;
  c.grid = {40, 30, 100.0, 100.0, 19.5, 14.5};
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      const double a = (u - 19.5) / 100.0, b = (v - 14.5) / 100.0;
      const double z = 1000.0 / (1.0 - 0.5 * a);  // the ray (a, b, 1) meets the plane here
      c.points.emplace_back(static_cast<float>(a * z), static_cast<float>(b * z),
                            static_cast<float>(z));
      if (!(u == 7 && v == 9)) c.pixels.push_back(v * 40 + u);
    }
  }
  c.points.erase(c.points.begin() + 9 * 40 + 7);  // a hole: its neighbours look past it
  std::vector<Eigen::Matrix3d> cov;
  const auto n = core::grid_normals(c, &cov, 1e-3);
  const Eigen::Vector3d expected = Eigen::Vector3d(0.5, 0.0, -1.0).normalized();
  for (std::size_t i = 0; i < n.size(); ++i) {
    ASSERT_LT((n[i] - expected).norm(), 1e-5) << i;
    EXPECT_NEAR(n[i].dot(cov[i] * n[i]), 1e-3, 1e-9);  // epsilon along the normal
  }
  c.pixels.pop_back();  // points and pixels disagree: no grid, no normals
  EXPECT_FALSE(c.has_grid());
  EXPECT_EQ(core::grid_normals(c)[0].squaredNorm(), 0.0);
}

TEST(GridPcaNormals, APlaneGivesItsNormalAndADepthStepIsNoNeighbour) {
  // z = 1000 + 0.5 x seen by a pinhole, with a block 40 mm nearer in columns 20-39: every
  // normal is the plane's, (0.5, 0, -1) / |.|, the pixels beside the step included, because the
  // block's points are more than 15 mm away.
  cloud::ViewCloud c;
  c.grid = {40, 30, 100.0, 100.0, 19.5, 14.5};
  for (int v = 0; v < 30; ++v) {
    for (int u = 0; u < 40; ++u) {
      const double a = (u - 19.5) / 100.0, b = (v - 14.5) / 100.0;
      const double z = (u < 20 ? 1000.0 : 960.0) / (1.0 - 0.5 * a);
      c.points.emplace_back(static_cast<float>(a * z), static_cast<float>(b * z),
                            static_cast<float>(z));
      c.pixels.push_back(v * 40 + u);
    }
  }
  std::vector<Eigen::Matrix3d> cov;
  const auto n = core::grid_pca_normals(c, 2, &cov, 1e-2);
  const Eigen::Vector3d expected = Eigen::Vector3d(0.5, 0.0, -1.0).normalized();
  for (std::size_t i = 0; i < n.size(); ++i) {
    ASSERT_LT((n[i] - expected).norm(), 1e-4) << i;
    EXPECT_NEAR(n[i].dot(cov[i] * n[i]), 1e-2, 1e-9);  // epsilon along the normal
  }
  // The cross-product stencil of grid_normals, by contrast, spans the step at column 19/20.
  const auto stencil = core::grid_normals(c);
  EXPECT_GT((stencil[5 * 40 + 19] - expected).norm(), 0.1);
  // A lone pixel (no neighbour within 15 mm) has no normal.
  c.points[0].z() -= 200.0f;
  EXPECT_EQ(core::grid_pca_normals(c, 2)[0].squaredNorm(), 0.0);
}

TEST(ProjectiveAssociation, RecoversAKnownMotionWithEveryPlaneResidual) {
  // The source is the grid surface moved by 3° and 5 mm; matched by projection into the
  // target's grid (a 5 x 5 px window) every plane residual lands within 0.05° and 0.3 mm, as
  // with the k-d tree.
  const cloud::ViewCloud t = grid_surface();
  const Eigen::Matrix4d T =
      tb::testing::motion_about(t.centroid().cast<double>(), 3.0, Eigen::Vector3d(0.3, 1.0, 0.2),
                                Eigen::Vector3d(4.0, -2.0, 3.0));
  const cloud::ViewCloud source = tb::testing::moved_cloud(t, T);
  // Each with the stencil's normals and with the grid-window PCA's (grid_normal_radius_px), and
  // the window's normals also under k-d-tree association.
  for (const Residual res : {Residual::PointToPlane, Residual::Symmetric, Residual::PlaneToPlane}) {
    for (const int radius : {0, 2}) {
      for (const auto assoc : {core::Association::Projective, core::Association::KdTree}) {
        if (radius == 0 && assoc == core::Association::KdTree) continue;
        ChainSpec spec;
        spec.residual = res;
        spec.association = assoc;
        spec.solver = res == Residual::PlaneToPlane ? core::Solver::LevenbergMarquardt
                                                    : core::Solver::GaussNewton;
        ChainParams p;
        p.grid_normal_radius_px = radius;
        const std::string what = std::string(core::to_string(res)) + " radius " +
                                 std::to_string(radius) +
                                 (assoc == core::Association::KdTree ? " k-d tree" : " projective");
        const RegistrationResult r = core::align(spec, p, source, t, Eigen::Matrix4d::Identity());
        ASSERT_TRUE(r.ok()) << r.message;
        const eval::TransformError e = error_of(r, T.inverse());
        EXPECT_LT(e.rotation_deg, 0.05) << what << " " << r.reason;
        EXPECT_LT(e.translation_mm, 0.3) << what;
        EXPECT_FALSE(r.iteration_cap_hit) << what;
      }
    }
  }
  // The shipped projective YAML methods do the same.
  std::size_t projective_methods = 0;
  for (const MethodInfo& info : registered_methods()) {
    if (info.definition.find("projective association") == std::string::npos) continue;
    ++projective_methods;
    const RegistrationResult y =
        make_method(info.name, MethodConfig{})->align(source, t, Eigen::Matrix4d::Identity());
    ASSERT_TRUE(y.ok()) << info.name << ": " << y.message;
    EXPECT_LT(error_of(y, T.inverse()).rotation_deg, 0.05) << info.name;
  }
  EXPECT_GE(projective_methods, 3u);
  // A target moved out of its camera's frame has no grid to project into: a failed run that
  // says so, not a wrong answer.
  ChainSpec spec;
  spec.association = core::Association::Projective;
  const RegistrationResult no_grid =
      core::align(spec, ChainParams{}, t, source, Eigen::Matrix4d::Identity());
  EXPECT_FALSE(no_grid.ok());
  EXPECT_NE(no_grid.message.find("projective association needs the target's depth grid"),
            std::string::npos);
}

TEST(ProjectiveAssociation, AKdTreeStartReachesAMotionBeyondTheWindow) {
  // 8° and 25 mm put the source tens of pixels off: the first iterations pair on the k-d tree
  // (kd_tree_iterations), the projective ones finish.
  const cloud::ViewCloud t = grid_surface();
  const Eigen::Matrix4d T =
      tb::testing::motion_about(t.centroid().cast<double>(), 8.0, Eigen::Vector3d(0.2, 1.0, 0.3),
                                Eigen::Vector3d(20.0, -12.0, 8.0));
  const cloud::ViewCloud source = tb::testing::moved_cloud(t, T);
  ChainSpec spec;
  spec.association = core::Association::Projective;
  ChainParams p;
  p.kd_tree_iterations = 2;
  p.max_correspondence_mm = 60.0;
  const RegistrationResult r = core::align(spec, p, source, t, Eigen::Matrix4d::Identity());
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GT(r.iterations, p.kd_tree_iterations);  // it went on by projection
  const eval::TransformError e = error_of(r, T.inverse());
  EXPECT_LT(e.rotation_deg, 0.05) << r.reason << " after " << r.iterations;
  EXPECT_LT(e.translation_mm, 0.3);
}

// `c` with depth noise of sd `sigma_mm` along each point's ray (a fixed seed; Box-Muller on
// mt19937's 32-bit draws, which the standard fixes).
cloud::ViewCloud with_depth_noise(cloud::ViewCloud c, double sigma_mm, unsigned seed) {
  std::mt19937 rng(seed);
  const auto uniform = [&] { return (static_cast<double>(rng()) + 0.5) / 4294967296.0; };
  for (auto& p : c.points) {
    const double g = std::sqrt(-2.0 * std::log(uniform())) * std::cos(2.0 * M_PI * uniform());
    p *= static_cast<float>(1.0 + sigma_mm * g / p.z());
  }
  return c;
}

TEST(PlaneAtCentroid, AveragesOutBothViewsDepthNoise) {
  // The grid surface, moved by 2° and 4 mm, every 16th point, 5 x 5 pixel PCA normals.
  const cloud::ViewCloud exact = grid_surface();
  const Eigen::Matrix4d T =
      tb::testing::motion_about(exact.centroid().cast<double>(), 2.0,
                                Eigen::Vector3d(0.3, 1.0, 0.2), Eigen::Vector3d(3.0, -2.0, 2.0));
  for (const auto assoc : {core::Association::KdTree, core::Association::Projective}) {
    const char* what = core::to_string(assoc);
    ChainSpec spec;
    spec.association = assoc;
    ChainParams p;
    p.grid_normal_radius_px = 2;
    p.source_stride = 16;
    ChainParams fit = p;
    fit.plane_at_centroid = true;
    // Without noise a fitted plane lies off a curved surface by a hair, the same in both views:
    // within 0.002° and 0.01 mm of the motion, as without.
    const RegistrationResult clean = core::align(spec, fit, tb::testing::moved_cloud(exact, T),
                                                 exact, Eigen::Matrix4d::Identity());
    ASSERT_TRUE(clean.ok()) << clean.message;
    EXPECT_LT(error_of(clean, T.inverse()).rotation_deg, 0.002) << what;
    EXPECT_LT(error_of(clean, T.inverse()).translation_mm, 0.01) << what;
    // Both views with 1.5 mm of independent depth noise (the Kinect's at 0.9 m), 8 draws. Against
    // the planes through the points each residual carries both points' noise; against the planes
    // fitted through their 25-pixel windows, about a fifth of it. The sampled points' own
    // scatter remains, so the mean rotation error falls to about half the plain one's (hence the
    // bound 0.6), not to a fifth.
    double plain_deg = 0.0, fitted_deg = 0.0;
    for (unsigned draw = 0; draw < 8; ++draw) {
      const cloud::ViewCloud t = with_depth_noise(exact, 1.5, 2 * draw);
      const cloud::ViewCloud source =
          tb::testing::moved_cloud(with_depth_noise(exact, 1.5, 2 * draw + 1), T);
      const RegistrationResult a = core::align(spec, p, source, t, Eigen::Matrix4d::Identity());
      const RegistrationResult b = core::align(spec, fit, source, t, Eigen::Matrix4d::Identity());
      ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
      plain_deg += error_of(a, T.inverse()).rotation_deg / 8.0;
      fitted_deg += error_of(b, T.inverse()).rotation_deg / 8.0;
    }
    EXPECT_LT(fitted_deg, 0.6 * plain_deg) << what << ": " << fitted_deg << " vs " << plain_deg;
  }
  // It is a point-to-plane part: with another residual, or with the projective stencil's
  // normals (no neighbourhood to fit), a failed run that says so.
  ChainParams p;
  p.plane_at_centroid = true;
  ChainSpec sym;
  sym.residual = Residual::Symmetric;
  const RegistrationResult r = core::align(sym, p, exact, exact, Eigen::Matrix4d::Identity());
  EXPECT_FALSE(r.ok());
  EXPECT_NE(r.message.find("plane_at_centroid needs the point_to_plane residual"),
            std::string::npos)
      << r.message;
  ChainSpec stencil;
  stencil.association = core::Association::Projective;
  EXPECT_FALSE(core::align(stencil, p, exact, exact, Eigen::Matrix4d::Identity()).ok());
}

TEST(YamlMethods, TheShippedOnesAreRegisteredAndRecoverTheMotion) {
  // Every YAML method found, so that a new method file is tested by adding it.
  const Case c = known_case();
  std::size_t yaml_methods = 0;
  for (const MethodInfo& info : registered_methods()) {
    if (info.definition.empty()) continue;  // a C++ method (test_methods.cpp)
    // Projective ones need a depth grid (ProjectiveAssociation.RecoversAKnownMotion...).
    if (info.definition.find("projective association") != std::string::npos) continue;
    ++yaml_methods;
    const std::string& name = info.name;
    const RegistrationResult r =
        make_method(name, MethodConfig{})->align(c.source, target(), Eigen::Matrix4d::Identity());
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    EXPECT_LT(error_of(r, c.T_true).rotation_deg, 0.1) << name;
    RegistrationResult scored = r;  // the stage scores every method alike
    score_result(c.source, target(), kScoreDistanceMm, scored);
    EXPECT_LT(scored.inlier_rms_mm, 0.5) << name;
  }
  EXPECT_GE(yaml_methods, 5u)
      << "the shipped k-d tree method files (pipeline/registration/methods/*.yaml)";
  // A parameter of the core is overridable like a C++ method's, and checked against its bounds.
  MethodConfig two;
  two.overrides["max_iterations"] = 2;
  two.overrides["cost_relative_change"] = 0;
  EXPECT_EQ(make_method("P2L", two)->align(c.source, target(), Eigen::Matrix4d::Identity()).reason,
            "iterations");
  MethodConfig bad;
  bad.overrides["trim_fraction"] = 2.0;
  EXPECT_THROW(make_method("P2L", bad), std::invalid_argument);
}

std::string load_error(const std::string& file_name, const std::string& text) {
  tb::testing::TempDir dir;
  std::ofstream(dir / file_name) << text;
  try {
    load_yaml_methods(dir.path());
  } catch (const io::DatasetError& e) {
    return e.what();
  }
  return "no error";
}

TEST(YamlMethods, ADeclaredChainLoadsAndBadFilesNameFileAndKey) {
  tb::testing::TempDir dir;
  std::ofstream(dir / "P2L_CAUCHY_TRIM.yaml")
      << "name: P2L_CAUCHY_TRIM\nresidual: point_to_plane\nkernel: cauchy\n"
         "params: {trim_fraction: 0.9, max_iterations: 40}\n";
  const auto methods = load_yaml_methods(dir.path());
  ASSERT_EQ(methods.size(), 1u);
  EXPECT_EQ(methods[0].name, "P2L_CAUCHY_TRIM");
  const Params p(methods[0].params, MethodConfig{});
  EXPECT_DOUBLE_EQ(p.get("trim_fraction"), 0.9);
  EXPECT_DOUBLE_EQ(p.get("max_iterations"), 40);
  EXPECT_NE(methods[0].definition.find("cauchy"), std::string::npos);

  std::string e = load_error("A.yaml", "name: A\nresidual: point_to_plane\nkernal: tukey\n");
  EXPECT_NE(e.find("A.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("kernal"), std::string::npos) << e;
  e = load_error("B.yaml", "name: B\nresidual: point_to_curve\n");
  EXPECT_NE(e.find("point_to_plane"), std::string::npos) << e;  // the choices are listed
  e = load_error("C.yaml", "name: D\nresidual: point_to_point\n");
  EXPECT_NE(e.find("is not the file's name"), std::string::npos) << e;
  e = load_error("E.yaml", "name: E\nresidual: symmetric\nparams: {trim_fraction: 3}\n");
  EXPECT_NE(e.find("params.trim_fraction"), std::string::npos) << e;
  e = load_error("F.yaml", "name: F\nresidual: symmetric\nparams: {iterations: 3}\n");
  EXPECT_NE(e.find("params.iterations: not a parameter"), std::string::npos) << e;
  e = load_error("G.yaml", "name: G\nresidual: symmetric\nparams: {plane_at_centroid: 1}\n");
  EXPECT_NE(e.find("G.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("params.plane_at_centroid: needs residual point_to_plane"), std::string::npos)
      << e;
}

}  // namespace
}  // namespace tb::reg
