#include "pipeline/registration/scoring.hpp"

#include <cmath>
#include <limits>

#include "eval/nearest.hpp"

namespace tb::reg {

void score_result(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                  double max_corr_mm, RegistrationResult& r) {
  if (target.points.empty() || source.points.empty()) return;
  const eval::NearestNeighbors nn(target.points);
  const Eigen::Matrix3f R = r.T_target_source.topLeftCorner<3, 3>().cast<float>();
  const Eigen::Vector3f t = r.T_target_source.topRightCorner<3, 1>().cast<float>();
  double sum = 0.0;
  long n = 0;
  const auto count = static_cast<long>(source.points.size());
#pragma omp parallel for reduction(+ : sum, n) schedule(static, 1024)
  for (long i = 0; i < count; ++i) {
    float d2 = 0.0f;
    nn.nearest(R * source.points[static_cast<std::size_t>(i)] + t, d2);
    if (d2 <= max_corr_mm * max_corr_mm) {
      sum += d2;
      ++n;
    }
  }
  r.fitness = n > 0 ? sum / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
  r.overlap_pct = 100.0 * static_cast<double>(n) / static_cast<double>(count);
  r.inlier_rms_mm =
      n > 0 ? std::sqrt(sum / static_cast<double>(n)) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace tb::reg
