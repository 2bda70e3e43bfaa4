#pragma once

// Descriptive statistics shared by every table: one small, tested module.

#include <cstddef>
#include <vector>

namespace tb::eval {

struct Summary {
  std::size_t count = 0;
  double mean = 0.0;
  double median = 0.0;
  double rms = 0.0;
  double std = 0.0;  // sample standard deviation (n - 1); 0 for n < 2
  double min = 0.0;
  double max = 0.0;
  double p90 = 0.0;
  double p95 = 0.0;
  double p99 = 0.0;
};

// Summary of `values` (copied; the percentiles as percentile_sorted gives them, found by
// selection). Empty input gives a zero Summary with count 0.
Summary summarize(std::vector<double> values);

// The q-th percentile (0..100) of ascending `sorted` values by linear interpolation between
// closest ranks (numpy's default, Excel's PERCENTILE.INC). Requires a non-empty input.
double percentile_sorted(const std::vector<double>& sorted, double q);

double mean(const std::vector<double>& values);
double median(std::vector<double> values);
// Sample standard deviation (divides by n - 1); 0 for fewer than two values.
double sample_std(const std::vector<double>& values);
// Population standard deviation (divides by n); 0 for an empty input.
double population_std(const std::vector<double>& values);

// The three summary rows of the thesis-layout tables: Average, Median, Standard deviation. The
// thesis's "Standard deviation" rows are population deviations: recomputed from its per-patient
// rows, table B.5 gives 7.55 / 9.54 / 9.55 with n and 7.72 / 9.75 / 9.77 with n - 1, and it
// prints the former (likewise table 5.1's 10.4 for the right pose's misses).
struct TableSummary {
  double average = 0.0;
  double median = 0.0;
  double std = 0.0;
  std::size_t count = 0;
};
TableSummary table_summary(const std::vector<double>& values);

}  // namespace tb::eval
