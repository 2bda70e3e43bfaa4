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
  if (misses > 0) {
    r.distance_error_mean_pct = sum / misses;
    r.distance_error_std_pct = std::sqrt(
        std::max(0.0, sum2 / misses - r.distance_error_mean_pct * r.distance_error_mean_pct));
  }
  return r;
}

}  // namespace tb::eval
