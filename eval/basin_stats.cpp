#include "eval/basin_stats.hpp"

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

}  // namespace tb::eval
