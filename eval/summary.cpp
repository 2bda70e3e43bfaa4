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

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  // percentile_sorted's 50 % without the sort: the two middle values by selection.
  const std::size_t lo = (values.size() - 1) / 2;
  std::nth_element(values.begin(), values.begin() + static_cast<long>(lo), values.end());
  if (values.size() % 2 == 1) return values[lo];
  const double hi = *std::min_element(values.begin() + static_cast<long>(lo) + 1, values.end());
  return values[lo] + 0.5 * (hi - values[lo]);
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
  // percentile_sorted's values without the sort (a model has ~1e5 distances): each percentile's
  // two order statistics by selection, in increasing order, each selection over the part of the
  // list at or above the previous one.
  std::size_t from = 0;
  const auto percentile = [&](double q) {
    const double pos = q / 100.0 * static_cast<double>(values.size() - 1);
    const auto k = static_cast<std::size_t>(std::floor(pos));
    const auto first = values.begin() + static_cast<long>(from);
    std::nth_element(first, values.begin() + static_cast<long>(k), values.end());
    from = k;
    const double at = values[k];
    if (k + 1 >= values.size()) return at;
    const double next = *std::min_element(values.begin() + static_cast<long>(k) + 1, values.end());
    return at + (pos - static_cast<double>(k)) * (next - at);
  };
  s.median = percentile(50.0);
  s.p90 = percentile(90.0);
  s.p95 = percentile(95.0);
  s.p99 = percentile(99.0);
  return s;
}

TableSummary table_summary(const std::vector<double>& values) {
  return {mean(values), median(values), population_std(values), values.size()};
}

}  // namespace tb::eval
