#pragma once

// `torsobench compare`: paired comparisons of methods over patients (docs/compare.md). Within a
// scenario, each method's cells are paired with the baseline method's cells of the same
// patients; per metric: the median and mean of the differences with seeded bootstrap intervals,
// wins / ties / losses (a tie is a difference within the metric's tie tolerance), Wilcoxon's
// signed-rank p-value and its Holm adjustment over the scenario's family of comparisons; across
// all methods, Friedman's test with the average ranks and Nemenyi's critical difference. With a
// second run (`against`) the pairs are the same cells of the two runs instead: before and after
// a change.

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace tb::reports {

// Whether a smaller value of a results.csv column is better (distances, errors, times) or a
// larger one (Jaccard, Dice, pose hits, point counts).
bool lower_is_better(const std::string& column);
// The difference below which two cells count as tied: 0.01 in the column's unit for mm, deg and
// pct columns, 1 ms for timings, 0.001 for Jaccard and Dice, else 1e-9.
double default_tie_tolerance(const std::string& column);
// The headline distance, model->reference inside the footprint, the F-score at 5 mm, the
// transform errors and the registration time.
const std::vector<std::string>& default_compare_metrics();

struct CompareOptions {
  std::filesystem::path run;
  std::filesystem::path against;                // empty: compare methods within `run`
  std::string baseline;                         // within-run mode; empty: the run's first method
  std::vector<std::string> metrics;             // empty: default_compare_metrics()
  std::string by = "scenario";                  // scenario | all (pairs are patient x scenario)
  std::map<std::string, double> tie_tolerance;  // per metric, overriding the default
  double level = 0.95;
  int resamples = 10000;
  std::uint64_t seed = 1;
  double alpha = 0.05;        // for the verdict, on the Holm-adjusted p
  std::filesystem::path out;  // compare.csv, friedman.csv, figures/; default RUN/compare
};

struct CompareRow {
  std::string scenario, method, baseline, metric;
  bool lower_is_better = true;
  std::size_t pairs = 0;
  std::optional<double> baseline_mean, method_mean;
  std::optional<double> diff_median, diff_median_low, diff_median_high;
  std::optional<double> diff_mean, diff_mean_low, diff_mean_high;
  int wins = 0, ties = 0, losses = 0;
  double tie_tolerance = 0.0;
  double w_plus = 0.0, w_minus = 0.0;  // signed-rank sums (method larger / smaller)
  double p_value = 1.0, p_holm = 1.0;
  std::string verdict;  // better | worse | no difference | tie | no pairs
};

struct FriedmanRow {
  std::string scenario, metric;
  bool lower_is_better = true;
  std::size_t blocks = 0;  // patients with a value for every method
  std::vector<std::string> methods;
  std::vector<double> average_ranks;  // 1 = best
  double chi_square = 0.0, p_value = 1.0;
  std::optional<double> critical_difference;
};

struct CompareOutcome {
  std::vector<CompareRow> rows;
  std::vector<FriedmanRow> friedman;  // within-run mode only
  std::string table;                  // readable text
  std::filesystem::path csv, friedman_csv;
  std::vector<std::filesystem::path> figures;
};

// The critical-difference diagram (Demsar 2006, figure 1) as SVG: the methods on their
// average-rank axis, best on the left, a bar joining every maximal group within the CD.
void write_cd_diagram(const std::filesystem::path& svg, const FriedmanRow& friedman);

struct RunResults;
// The comparisons of run `a`'s methods (or, with `b`, of a's cells against b's), without writing
// anything; `options.run`, `out` and `against` only label. Throws std::invalid_argument for an
// unknown metric, method or `by`.
CompareOutcome compare_results(const RunResults& a, const RunResults* b,
                               const CompareOptions& options);

// Throws std::invalid_argument for an unknown metric, method or `by`, std::runtime_error naming
// the file when a run cannot be read.
CompareOutcome compare_runs(const CompareOptions& options);

}  // namespace tb::reports
