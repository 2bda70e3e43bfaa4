#include "eval/summary.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace tb::eval {

double percentile_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) throw std::invalid_argument("percentile of an empty list");
  const double pos = std::clamp(q, 0.0, 100.0) / 100.0 * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, sorted.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return sorted[lo] + frac * (sorted[hi] - sorted[lo]);
}

double mean(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  // Pairwise-accurate enough for 1e6 values in double; Kahan is not needed at mm scale.
  return std::accumulate(values.begin(), values.end(), 0.0) / static_cast<double>(values.size());
}

namespace {

// percentile_sorted's q-th percentile of `values` without sorting them: its two order statistics
// by selection. Selections in increasing q reuse the previous ones: every value before `from`
// (the last selected position) is at most the ones after it, so each selection runs over the
// rest of the list only.
double select_percentile(std::vector<double>& values, double q, std::size_t& from) {
  const double pos = q / 100.0 * static_cast<double>(values.size() - 1);
  const auto k = static_cast<std::size_t>(std::floor(pos));
  std::nth_element(values.begin() + static_cast<long>(from), values.begin() + static_cast<long>(k),
                   values.end());
  from = k;
  const double at = values[k];
  const double frac = pos - static_cast<double>(k);
  if (frac == 0.0 || k + 1 >= values.size()) return at;
  const double next = *std::min_element(values.begin() + static_cast<long>(k) + 1, values.end());
  return at + frac * (next - at);
}

}  // namespace

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::size_t from = 0;
  return select_percentile(values, 50.0, from);
}

double sample_std(const std::vector<double>& values) {
  if (values.size() < 2) return 0.0;
  const double m = mean(values);
  double ss = 0.0;
  for (const double v : values) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(values.size() - 1));
}

double population_std(const std::vector<double>& values) {
  if (values.empty()) return 0.0;
  const double m = mean(values);
  double ss = 0.0;
  for (const double v : values) ss += (v - m) * (v - m);
  return std::sqrt(ss / static_cast<double>(values.size()));
}

Summary summarize(std::vector<double> values) {
  Summary s;
  s.count = values.size();
  if (values.empty()) return s;
  s.mean = mean(values);
  s.std = sample_std(values);
  double sq = 0.0;
  for (const double v : values) sq += v * v;
  s.rms = std::sqrt(sq / static_cast<double>(values.size()));
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  s.min = *lo;
  s.max = *hi;
  // The percentiles by selection, not a sort: a model has ~1e5 distances per direction.
  std::size_t from = 0;
  s.median = select_percentile(values, 50.0, from);
  s.p90 = select_percentile(values, 90.0, from);
  s.p95 = select_percentile(values, 95.0, from);
  s.p99 = select_percentile(values, 99.0, from);
  return s;
}

TableSummary table_summary(const std::vector<double>& values) {
  return {mean(values), median(values), population_std(values), values.size()};
}

}  // namespace tb::eval
