#include "eval/pose_hits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace tb::eval {

PoseHit evaluate_pose(std::int64_t selected, std::int64_t first, std::int64_t last,
                      std::int64_t footage_frames) {
  PoseHit h;
  if (selected >= first && selected <= last) {
    h.hit = true;
    return h;
  }
  h.distance_frames = selected < first ? selected - first : selected - last;
  h.distance_pct = footage_frames > 0 ? 100.0 * static_cast<double>(std::llabs(h.distance_frames)) /
                                            static_cast<double>(footage_frames)
                                      : 0.0;
  return h;
}

Proportion wilson_interval(int hits, int n, double z) {
  Proportion r;
  if (n <= 0) return r;
  const double p = static_cast<double>(hits) / n, z2n = z * z / n;
  const double center = (p + z2n / 2.0) / (1.0 + z2n);
  const double half = z / (1.0 + z2n) * std::sqrt(p * (1.0 - p) / n + z2n / (4.0 * n));
  r.lo = std::max(0.0, center - half);
  r.hi = std::min(1.0, center + half);
  return r;
}

PoseRate summarise_poses(const std::vector<PoseHit>& hits) {
  PoseRate r;
  r.patients = static_cast<int>(hits.size());
  double sum = 0.0, sum2 = 0.0;
  int misses = 0;
  for (const auto& h : hits) {
    if (h.hit) {
      ++r.hits;
      continue;
    }
    if (!h.selected) continue;
    ++misses;
    sum += h.distance_pct;
    sum2 += h.distance_pct * h.distance_pct;
  }
  if (r.patients > 0) r.success_rate_pct = 100.0 * r.hits / r.patients;
  const Proportion ci = wilson_interval(r.hits, r.patients);
  r.success_ci95_lo_pct = 100.0 * ci.lo;
  r.success_ci95_hi_pct = 100.0 * ci.hi;
  if (misses > 0) {
    r.distance_error_mean_pct = sum / misses;
    r.distance_error_std_pct = std::sqrt(
        std::max(0.0, sum2 / misses - r.distance_error_mean_pct * r.distance_error_mean_pct));
  }
  return r;
}

}  // namespace tb::eval
