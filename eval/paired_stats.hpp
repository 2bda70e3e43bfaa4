#pragma once

// Paired comparisons of methods over patients (docs/compare.md): the signed-rank test, a seeded
// bootstrap interval, Holm's step-down correction, and Friedman's test with the Nemenyi critical
// difference. Pure functions on plain vectors.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace tb::eval {

// Wilcoxon's signed-rank test, two-sided, on paired differences. Differences within
// `zero_tolerance` of 0 are dropped (Wilcoxon's convention for ties at zero); tied |d| share their
// average rank. The p-value is exact — the permutation distribution of W+ over the 2^n sign
// assignments of the observed ranks, so also with tied ranks — for n <= kExactMaxPairs, and
// otherwise the normal approximation with the tie and continuity corrections.
struct SignedRankTest {
  std::size_t n = 0;  // pairs left after dropping the zeros
  double w_plus = 0.0, w_minus = 0.0;
  double p_value = 1.0;  // 1 when n == 0
  bool exact = true;
};
inline constexpr std::size_t kExactMaxPairs = 200;
SignedRankTest wilcoxon_signed_rank(const std::vector<double>& differences,
                                    double zero_tolerance = 0.0);

// A percentile-bootstrap interval of the mean or the median of `values`: `resamples` resamples
// with replacement drawn from a generator seeded with `seed`, so the same input and seed give the
// same interval on every run. Empty input gives nullopt.
enum class Statistic { Mean, Median };
struct Interval {
  double low = 0.0, high = 0.0;
};
std::optional<Interval> bootstrap_interval(const std::vector<double>& values, Statistic statistic,
                                           double level = 0.95, int resamples = 10000,
                                           std::uint64_t seed = 1);

// Holm's step-down adjustment of a family of p-values (same order as the input; each capped at
// 1 and made monotone in the sorted order).
std::vector<double> holm_adjust(const std::vector<double>& p_values);

// Friedman's test of k treatments over n blocks: `table[block][treatment]`. Within each block the
// treatments are ranked, 1 the best (the lowest value when `lower_is_better`); tied values share
// their average rank and the statistic carries the tie correction (as R's friedman.test). The
// p-value is the chi-square upper tail with k - 1 degrees of freedom. The critical difference of
// the average ranks is Nemenyi's at alpha 0.05 (Demsar 2006, table 5a; nullopt beyond k = 10).
struct FriedmanTest {
  std::size_t blocks = 0, treatments = 0;
  std::vector<double> average_ranks;  // per treatment
  double chi_square = 0.0;
  double p_value = 1.0;
  std::optional<double> critical_difference;
};
// Throws std::invalid_argument when blocks have different lengths or k < 2.
FriedmanTest friedman(const std::vector<std::vector<double>>& table, bool lower_is_better = true);

// Bland and Altman's agreement of two measurements of the same subjects (Lancet 1986): the
// differences a - b, their mean (the bias) and sample standard deviation, and the 95 % limits of
// agreement bias +- 1.96 SD; with each pair's mean (a + b) / 2, the plot's x. nullopt for fewer
// than two pairs; sizes that differ are std::invalid_argument.
struct BlandAltman {
  std::size_t n = 0;
  double bias = 0.0, sd = 0.0;
  double lower = 0.0, upper = 0.0;  // the limits of agreement
  std::vector<double> means, differences;
};
std::optional<BlandAltman> bland_altman(const std::vector<double>& a, const std::vector<double>& b);

// Repeatability of a measure over repeated measurements of each subject (`groups[subject]`): the
// standard error of measurement SEM = sqrt(pooled within-subject variance), the variance of each
// subject's values about its own mean (n - 1) pooled over the subjects with at least two, and the
// smallest detectable change SDC = 1.96 sqrt(2) SEM (a change between two measurements larger
// than it is real at 95 %). SEM % is SEM over the mean of every value. nullopt when no subject
// has two values.
struct Repeatability {
  std::size_t subjects = 0, values = 0;  // those that count
  double sem = 0.0, sem_pct = 0.0, sdc = 0.0;
};
std::optional<Repeatability> repeatability(const std::vector<std::vector<double>>& groups);

// The upper tail of the chi-square distribution with `dof` degrees of freedom at `x`.
double chi_square_upper_tail(double x, double dof);

}  // namespace tb::eval
