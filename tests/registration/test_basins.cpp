// The convergence-basin protocol (pipeline/registration/basins.hpp): exact perturbations, the
// same starts for every method, a success curve that falls where a known basin ends, Wilson's
// interval on a hand-computed case, and the options' errors.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "eval/basin_stats.hpp"
#include "eval/pose_hits.hpp"
#include "eval/transform_error.hpp"
#include "pipeline/registration/basins.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/torso_cloud.hpp"

namespace tb::reg {
namespace {

using tb::testing::error_of;

// The phantom torso's front and the same cloud moved by the known motion.
RegistrationPair torso_pair() {
  RegistrationPair p;
  p.name = "torso";
  p.target = tb::testing::phantom_torso_front();
  const Eigen::Matrix4d T = tb::testing::known_torso_motion();
  p.source = tb::testing::moved_cloud(p.target, T);
  p.T_true = T.inverse();
  return p;
}

// A method with a known basin: from a start within `basin_deg` of the truth it returns the
// truth, from farther it returns its start (as a method stuck in a local minimum does).
class KnownBasin : public Method {
 public:
  KnownBasin(Eigen::Matrix4d truth, Eigen::Vector3d centre, double basin_deg)
      : truth_(std::move(truth)), centre_(std::move(centre)), basin_deg_(basin_deg) {}
  RegistrationResult align(const cloud::ViewCloud&, const cloud::ViewCloud&,
                           const Eigen::Matrix4d& T_init) const override {
    RegistrationResult r;
    const double off = eval::transform_error_at(T_init, truth_, centre_).rotation_deg;
    r.T_target_source = off <= basin_deg_ ? truth_ : T_init;
    r.iterations = 1;
    r.reason = "transform";
    return r;
  }

 private:
  Eigen::Matrix4d truth_;
  Eigen::Vector3d centre_;
  double basin_deg_;
};

TEST(Basins, APerturbationIsExactlyItsLevelAndTheSameForEveryMethod) {
  const RegistrationPair p = torso_pair();
  const Eigen::Vector3d c = p.source.centroid().cast<double>();
  std::set<std::string> starts;
  for (int draw = 0; draw < 8; ++draw) {
    const Eigen::Matrix4d D = basin_perturbation(c, 15.0, 25.0, 7, p.name, 3, draw);
    const eval::TransformError e = eval::transform_error_at(*p.T_true * D, *p.T_true, c);
    EXPECT_NEAR(e.rotation_deg, 15.0, 1e-9);
    EXPECT_NEAR(e.translation_mm, 25.0, 1e-9);
    // A pure function of (seed, pair, level, draw).
    EXPECT_EQ(D, basin_perturbation(c, 15.0, 25.0, 7, p.name, 3, draw));
    starts.insert(std::to_string(D(0, 1)) + std::to_string(D(1, 2)));
  }
  EXPECT_EQ(starts.size(), 8u) << "the draws differ";
  EXPECT_NE(basin_perturbation(c, 15.0, 25.0, 8, p.name, 3, 0),
            basin_perturbation(c, 15.0, 25.0, 7, p.name, 3, 0));
  EXPECT_NE(basin_perturbation(c, 15.0, 25.0, 7, "other", 3, 0),
            basin_perturbation(c, 15.0, 25.0, 7, p.name, 3, 0));
  // Level 0 is the truth itself.
  EXPECT_TRUE(
      basin_perturbation(c, 0.0, 0.0, 7, p.name, 0, 0).isApprox(Eigen::Matrix4d::Identity()));
}

TEST(Basins, TheSuccessCurveFallsWhereAKnownBasinEnds) {
  const RegistrationPair p = torso_pair();
  const KnownBasin method(*p.T_true, p.source.centroid().cast<double>(), 12.0);
  BasinProtocol protocol;
  protocol.rotation_deg = {0, 5, 10, 15, 20};
  protocol.translation_mm = {0, 2, 4, 6, 8};  // within the 10 mm bound once converged
  protocol.draws = 6;
  protocol.validate();
  std::vector<BasinTrial> trials;
  for (int l = 0; l < 5; ++l)
    for (int d = 0; d < protocol.draws; ++d)
      trials.push_back(run_basin_trial(p, "known", method, protocol, l, d));
  const auto cells = summarize_basins(trials, {"known"}, protocol);
  ASSERT_EQ(cells.size(), 5u);
  const std::vector<double> expected = {1, 1, 1, 0, 0};  // the basin is 12°
  for (std::size_t l = 0; l < 5; ++l) {
    EXPECT_EQ(cells[l].runs, 6);
    EXPECT_EQ(cells[l].success_rate, expected[l]) << protocol.rotation_deg[l];
    // A failure returns its start: the error quantiles are the level's.
    if (expected[l] == 0) EXPECT_NEAR(cells[l].rotation_q50, protocol.rotation_deg[l], 1e-9);
  }
  EXPECT_EQ(basin_radii(cells, {"known"}, protocol), std::vector<double>{10.0});
}

TEST(Basins, ARealMethodConvergesFromSmallPerturbationsOfTheTorso) {
  const RegistrationPair p = torso_pair();
  BasinProtocol protocol;
  protocol.rotation_deg = {0, 2.5, 5};
  protocol.draws = 3;
  const auto method = make_method("P2L", MethodConfig{});
  std::vector<BasinTrial> trials;
  for (int l = 0; l < 3; ++l)
    for (int d = 0; d < protocol.draws; ++d)
      trials.push_back(run_basin_trial(p, "P2L", *method, protocol, l, d));
  for (const auto& t : trials) {
    EXPECT_EQ(t.status, "ok");
    // Noise-free, identical clouds: every start this close must end within 2° / 10 mm.
    EXPECT_TRUE(t.success) << t.level_deg << " " << t.rotation_error_deg << " "
                           << t.translation_error_mm;
    EXPECT_NEAR(t.start_rotation_deg, t.level_deg, 1e-9);
    EXPECT_NEAR(t.start_translation_mm, t.level_mm, 1e-9);
  }
  // The default translations are the levels' proportion of 50 mm.
  EXPECT_EQ(protocol.translations(), (std::vector<double>{0, 25, 50}));
}

TEST(Basins, WilsonsIntervalAndTheRadiusOnHandComputedCases) {
  // 8 of 10 at z = 1.96: centre (0.8 + 0.19208) / 1.38416 = 0.71674, half-width
  // 1.96 · sqrt(0.016 + 0.009604) / 1.38416 = 0.22659.
  const eval::Proportion p = eval::wilson_interval(8, 10, 1.96);
  EXPECT_NEAR(p.lo, 0.49016, 1e-4);
  EXPECT_NEAR(p.hi, 0.94333, 1e-4);
  // The radius is the last level of an unbroken run at >= 90 %.
  EXPECT_EQ(eval::basin_radius({0, 5, 10, 20}, {1.0, 0.95, 0.85, 0.95}), 5.0);
  EXPECT_EQ(eval::basin_radius({0, 5, 10}, {1.0, 0.9, 0.9}), 10.0);
  EXPECT_EQ(eval::basin_radius({0, 5}, {0.5, 1.0}), -1.0);
  // McNemar exact: 1 vs 9 discordant pairs, 2 · (C(10,0) + C(10,1)) / 2^10 = 22 / 1024.
  EXPECT_NEAR(eval::mcnemar_exact_p(1, 9), 22.0 / 1024.0, 1e-12);
  EXPECT_NEAR(eval::mcnemar_exact_p(9, 1), 22.0 / 1024.0, 1e-12);
  EXPECT_EQ(eval::mcnemar_exact_p(0, 0), 1.0);
  EXPECT_EQ(eval::mcnemar_exact_p(5, 5), 1.0);
}

TEST(Basins, BadOptionsAreErrorsNamingTheOption) {
  const auto error = [](BasinProtocol p) { return error_of([&] { p.validate(); }); };
  BasinProtocol p;
  p.rotation_deg = {};
  EXPECT_EQ(error(p).rfind("--levels: the list of levels is empty", 0), 0u) << error(p);
  p.rotation_deg = {0, -5};
  EXPECT_EQ(error(p).rfind("--levels: ", 0), 0u) << error(p);
  p.rotation_deg = {10, 5};
  EXPECT_NE(error(p).find("must ascend"), std::string::npos) << error(p);
  p.rotation_deg = {0, 5};
  p.translation_mm = {0, -1};
  EXPECT_EQ(error(p).rfind("--translations: ", 0), 0u) << error(p);
  p.translation_mm = {0};
  EXPECT_NE(error(p).find("one per level"), std::string::npos) << error(p);
  p.translation_mm = {};
  p.draws = 0;
  EXPECT_EQ(error(p).rfind("--draws: ", 0), 0u) << error(p);
}

}  // namespace
}  // namespace tb::reg
