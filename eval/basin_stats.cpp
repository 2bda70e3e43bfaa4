#include "eval/basin_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tb::eval {

double basin_radius(const std::vector<double>& levels, const std::vector<double>& rates,
                    double threshold) {
  if (levels.size() != rates.size())
    throw std::invalid_argument("basin_radius: one rate per level");
  double radius = -1.0;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    if (i > 0 && levels[i] < levels[i - 1])
      throw std::invalid_argument("basin_radius: levels must ascend");
    if (rates[i] < threshold) break;
    radius = levels[i];
  }
  return radius;
}

double mcnemar_exact_p(int b, int c) {
  if (b < 0 || c < 0) throw std::invalid_argument("mcnemar_exact_p: counts must be >= 0");
  const int n = b + c, k = std::min(b, c);
  if (n == 0) return 1.0;
  // P(X <= k) for X ~ binomial(n, 1/2), in logs so that large n does not overflow.
  double tail = 0.0;
  for (int i = 0; i <= k; ++i)
    tail += std::exp(std::lgamma(n + 1.0) - std::lgamma(i + 1.0) - std::lgamma(n - i + 1.0) -
                     n * std::log(2.0));
  return std::min(1.0, 2.0 * tail);
}

}  // namespace tb::eval
