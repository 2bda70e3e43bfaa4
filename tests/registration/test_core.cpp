// The registration core's parts on analytic data: every residual recovers a known motion, the
// kernels weigh as their formulas say and keep planted outliers out, each termination criterion
// ends the run it should; YAML methods load, and bad files are errors naming file and key.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <fstream>
#include <random>

#include "eval/transform_error.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/registration/core/icp_core.hpp"
#include "pipeline/registration/core/yaml_methods.hpp"
#include "pipeline/registration/method.hpp"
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
  // Too few points: failed, not an exception.
  cloud::ViewCloud two;
  two.points = {{0, 0, 900}, {1, 0, 900}};
  EXPECT_EQ(core::align(spec, {}, two, target(), far).status, "failed");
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

TEST(YamlMethods, TheShippedOnesAreRegisteredAndRecoverTheMotion) {
  const Case c = known_case();
  for (const char* name : {"P2P", "P2L", "P2L_TUKEY", "SYM_CORE", "GICP"}) {
    const RegistrationResult r =
        make_method(name, MethodConfig{})->align(c.source, target(), Eigen::Matrix4d::Identity());
    ASSERT_TRUE(r.ok()) << name << ": " << r.message;
    EXPECT_LT(error_of(r, c.T_true).rotation_deg, 0.1) << name;
    EXPECT_LT(r.inlier_rms_mm, 0.5) << name;  // scored like every other method
    EXPECT_FALSE(method_info(name).definition.empty());
  }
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
}

}  // namespace
}  // namespace tb::reg
