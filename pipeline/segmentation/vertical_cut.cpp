#include "pipeline/segmentation/vertical_cut.hpp"

namespace tb::seg {

double mean_x(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) return 0.0;
  double s = 0.0;
  for (const auto& p : points) s += p.x();
  return s / static_cast<double>(points.size());
}

std::vector<bool> vertical_cut(const std::vector<Eigen::Vector3f>& points, double x_limit) {
  const bool positive_side = mean_x(points) >= x_limit;
  std::vector<bool> keep(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    keep[i] = positive_side ? points[i].x() >= x_limit : points[i].x() <= x_limit;
  }
  return keep;
}

}  // namespace tb::seg
