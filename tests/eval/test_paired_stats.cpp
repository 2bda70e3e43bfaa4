#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "eval/paired_stats.hpp"

namespace tb::eval {
namespace {

// Hollander & Wolfe (1973, p. 29), the depression-scale example of R's ?wilcox.test: x (first
// visit) minus y (second visit) for 9 patients.
std::vector<double> depression_differences() {
  const std::vector<double> x = {1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30};
  const std::vector<double> y = {0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29};
  std::vector<double> d;
  for (std::size_t i = 0; i < x.size(); ++i) d.push_back(x[i] - y[i]);
  return d;
}

TEST(SignedRank, HandComputedExactValue) {
  // |d| ranked: 0.01 (1), 0.08 (2, negative), 0.147 (3, negative), 0.43 ... 1.022 (4..9), so
  // W- = 5 and W+ = 40. Of the 2^9 = 512 sign assignments, 10 give W+ <= 5 (the subsets of
  // {1..9} summing to at most 5), so the two-sided p is 2 * 10 / 512.
  const SignedRankTest t = wilcoxon_signed_rank(depression_differences());
  EXPECT_EQ(t.n, 9u);
  EXPECT_DOUBLE_EQ(t.w_plus, 40.0);
  EXPECT_DOUBLE_EQ(t.w_minus, 5.0);
  EXPECT_TRUE(t.exact);
  EXPECT_NEAR(t.p_value, 20.0 / 512.0, 1e-12);
  // Swapping the samples mirrors W+ and W- and keeps the two-sided p.
  std::vector<double> neg = depression_differences();
  for (double& d : neg) d = -d;
  const SignedRankTest m = wilcoxon_signed_rank(neg);
  EXPECT_DOUBLE_EQ(m.w_plus, 5.0);
  EXPECT_NEAR(m.p_value, t.p_value, 1e-12);
}

TEST(SignedRank, TiedRanksAndZeros) {
  // Zeros (within the tolerance) are dropped; |d| = 1, 1, 2, 2 rank 1.5, 1.5, 3.5, 3.5, so W+ =
  // 8.5. W+ >= 8.5 on 3 of the 16 sign assignments (those whose negatives sum to <= 1.5), and
  // W+ <= 8.5 on 13: p = 2 * 3 / 16.
  const SignedRankTest t = wilcoxon_signed_rank({1.0, -1.0, 2.0, 2.0, 0.0, 1e-9}, 1e-6);
  EXPECT_EQ(t.n, 4u);
  EXPECT_DOUBLE_EQ(t.w_plus, 8.5);
  EXPECT_DOUBLE_EQ(t.w_minus, 1.5);
  EXPECT_NEAR(t.p_value, 6.0 / 16.0, 1e-12);
}

TEST(SignedRank, NoDifferenceGivesPOne) {
  const SignedRankTest t = wilcoxon_signed_rank({0.0, 0.0, 0.0});
  EXPECT_EQ(t.n, 0u);
  EXPECT_EQ(t.p_value, 1.0);
  EXPECT_THROW(wilcoxon_signed_rank({1.0, NAN}), std::invalid_argument);
}

TEST(SignedRank, LargeSamplesUseTheNormalApproximation) {
  // 250 positive differences: W+ = n(n+1)/2, z ~ 13.7, p far below any level.
  std::vector<double> d;
  for (int i = 1; i <= 250; ++i) d.push_back(0.01 * i);
  const SignedRankTest t = wilcoxon_signed_rank(d);
  EXPECT_FALSE(t.exact);
  EXPECT_LT(t.p_value, 1e-30);
  // Alternating signs with equal magnitudes in pairs: W+ = W-, no evidence either way.
  std::vector<double> s;
  for (int i = 1; i <= 150; ++i) {
    s.push_back(0.01 * i);
    s.push_back(-0.01 * i);
  }
  EXPECT_GT(wilcoxon_signed_rank(s).p_value, 0.99);
}

TEST(Bootstrap, ConstantShiftGivesTheShift) {
  const std::vector<double> shift(9, 0.7);
  for (const Statistic s : {Statistic::Mean, Statistic::Median}) {
    const auto iv = bootstrap_interval(shift, s, 0.95, 2000, 7);
    ASSERT_TRUE(iv);
    EXPECT_NEAR(iv->low, 0.7, 1e-12);
    EXPECT_NEAR(iv->high, 0.7, 1e-12);
  }
  EXPECT_FALSE(bootstrap_interval({}, Statistic::Mean));
  EXPECT_THROW(bootstrap_interval(shift, Statistic::Mean, 1.5), std::invalid_argument);
}

TEST(Bootstrap, SeededAndAroundTheEstimate) {
  const std::vector<double> d = depression_differences();
  const auto a = bootstrap_interval(d, Statistic::Mean, 0.95, 5000, 42);
  const auto b = bootstrap_interval(d, Statistic::Mean, 0.95, 5000, 42);
  ASSERT_TRUE(a && b);
  EXPECT_EQ(a->low, b->low);
  EXPECT_EQ(a->high, b->high);
  // The sample mean is 0.4317; the interval holds it and lies within the data's range.
  EXPECT_LT(a->low, 0.4317);
  EXPECT_GT(a->high, 0.4317);
  EXPECT_GT(a->low, -0.147);
  EXPECT_LT(a->high, 1.022);
  // A narrower level gives a narrower interval from the same resamples.
  const auto c = bootstrap_interval(d, Statistic::Mean, 0.5, 5000, 42);
  EXPECT_GT(c->low, a->low);
  EXPECT_LT(c->high, a->high);
}

TEST(Holm, StepDownByHand) {
  // Sorted: 0.005 x 4 = 0.02, 0.01 x 3 = 0.03, 0.03 x 2 = 0.06, 0.04 x 1 = 0.04 -> 0.06
  // (monotone).
  const std::vector<double> adj = holm_adjust({0.01, 0.04, 0.03, 0.005});
  ASSERT_EQ(adj.size(), 4u);
  EXPECT_NEAR(adj[0], 0.03, 1e-15);
  EXPECT_NEAR(adj[1], 0.06, 1e-15);
  EXPECT_NEAR(adj[2], 0.06, 1e-15);
  EXPECT_NEAR(adj[3], 0.02, 1e-15);
  EXPECT_EQ(holm_adjust({0.6, 0.7})[1], 1.0);
}

TEST(ChiSquare, KnownTails) {
  // Two degrees of freedom: the tail is exp(-x / 2); one degree: 3.841459 is the 5 % point.
  EXPECT_NEAR(chi_square_upper_tail(6.0, 2.0), std::exp(-3.0), 1e-12);
  EXPECT_NEAR(chi_square_upper_tail(3.841459, 1.0), 0.05, 1e-6);
  EXPECT_NEAR(chi_square_upper_tail(0.5, 4.0), 1.25 * std::exp(-0.25), 1e-12);
  EXPECT_EQ(chi_square_upper_tail(0.0, 3.0), 1.0);
}

TEST(Friedman, OneTreatmentAlwaysBest) {
  // Ranks 1, 2, 3 in each of 3 blocks: rank sums 3, 6, 9, chi2 = 12 * 18 / (3 * 3 * 4) = 6 and
  // p = exp(-3); the Nemenyi CD is 2.343 * sqrt(3 * 4 / (6 * 3)).
  const FriedmanTest f = friedman({{1.0, 2.0, 3.0}, {0.5, 0.9, 4.0}, {2.0, 3.0, 3.5}});
  EXPECT_EQ(f.blocks, 3u);
  ASSERT_EQ(f.average_ranks.size(), 3u);
  EXPECT_DOUBLE_EQ(f.average_ranks[0], 1.0);
  EXPECT_DOUBLE_EQ(f.average_ranks[2], 3.0);
  EXPECT_NEAR(f.chi_square, 6.0, 1e-12);
  EXPECT_NEAR(f.p_value, std::exp(-3.0), 1e-12);
  ASSERT_TRUE(f.critical_difference);
  EXPECT_NEAR(*f.critical_difference, 2.343 * std::sqrt(12.0 / 18.0), 1e-12);
  // Higher is better reverses the ranks.
  const FriedmanTest h = friedman({{1.0, 2.0, 3.0}, {0.5, 0.9, 4.0}, {2.0, 3.0, 3.5}}, false);
  EXPECT_DOUBLE_EQ(h.average_ranks[0], 3.0);
  EXPECT_THROW(friedman({{1.0, 2.0}, {1.0}}), std::invalid_argument);
}

TEST(Friedman, TextbookExampleWithTies) {
  // Hollander & Wolfe (1973, p. 140): times to round first base by three methods (round out,
  // narrow angle, wide angle) for 22 players, the example of R's ?friedman.test, which reports
  // "Friedman chi-squared = 11.143, df = 2, p-value = 0.003805" (tie-corrected).
  const std::vector<std::vector<double>> t = {
      {5.40, 5.50, 5.55}, {5.85, 5.70, 5.75}, {5.20, 5.60, 5.50}, {5.55, 5.50, 5.40},
      {5.90, 5.85, 5.70}, {5.45, 5.55, 5.60}, {5.40, 5.40, 5.35}, {5.45, 5.50, 5.35},
      {5.25, 5.15, 5.00}, {5.85, 5.80, 5.70}, {5.25, 5.20, 5.10}, {5.65, 5.55, 5.45},
      {5.60, 5.35, 5.45}, {5.05, 5.00, 4.95}, {5.50, 5.50, 5.40}, {5.45, 5.55, 5.50},
      {5.55, 5.55, 5.35}, {5.45, 5.50, 5.55}, {5.50, 5.45, 5.25}, {5.65, 5.60, 5.40},
      {5.70, 5.65, 5.55}, {6.30, 6.30, 6.25}};
  const FriedmanTest f = friedman(t);
  EXPECT_EQ(f.blocks, 22u);
  EXPECT_NEAR(f.chi_square, 11.143, 5e-4);
  EXPECT_NEAR(f.p_value, 0.003805, 5e-7);
  // The wide angle is fastest on most players: the lowest average rank.
  EXPECT_LT(f.average_ranks[2], f.average_ranks[0]);
  EXPECT_LT(f.average_ranks[2], f.average_ranks[1]);
}

// A table worked by hand: differences -1, 1, 2, -1; bias 0.25; SD sqrt(6.75 / 3) = 1.5 (n - 1);
// limits 0.25 -+ 1.96 x 1.5 = -2.69 and 3.19; the means 10.5, 11.5, 14, 20.5.
TEST(BlandAltman, AHandComputedTable) {
  const auto r = bland_altman({10, 12, 15, 20}, {11, 11, 13, 21});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->n, 4u);
  EXPECT_DOUBLE_EQ(r->bias, 0.25);
  EXPECT_DOUBLE_EQ(r->sd, 1.5);
  EXPECT_NEAR(r->lower, -2.69, 1e-12);
  EXPECT_NEAR(r->upper, 3.19, 1e-12);
  EXPECT_EQ(r->means, (std::vector<double>{10.5, 11.5, 14.0, 20.5}));
  EXPECT_EQ(r->differences, (std::vector<double>{-1, 1, 2, -1}));
  EXPECT_FALSE(bland_altman({1}, {2}));  // one pair has no spread
  EXPECT_THROW(bland_altman({1, 2}, {1}), std::invalid_argument);
}

// Two subjects measured three and two times, by hand: {10, 12, 14} about 12 gives 8, {20, 22}
// about 21 gives 2; pooled over 2 + 1 degrees of freedom, 10 / 3, SEM = 1.826; SDC = 1.96 x
// sqrt(2) x SEM = 5.06; the mean of the five values 15.6, SEM % = 11.7. A subject measured once
// does not count.
TEST(Repeatability, AHandComputedTable) {
  const auto r = repeatability({{10, 12, 14}, {20, 22}, {99}});
  ASSERT_TRUE(r);
  EXPECT_EQ(r->subjects, 2u);
  EXPECT_EQ(r->values, 5u);
  EXPECT_NEAR(r->sem, std::sqrt(10.0 / 3.0), 1e-12);
  EXPECT_NEAR(r->sdc, 1.96 * std::sqrt(2.0) * std::sqrt(10.0 / 3.0), 1e-12);
  EXPECT_NEAR(r->sem_pct, 100.0 * std::sqrt(10.0 / 3.0) / 15.6, 1e-9);
  EXPECT_FALSE(repeatability({{1}, {2}}));
}

}  // namespace
}  // namespace tb::eval
