#pragma once

// Pose-selection evaluation (thesis §5.1): a selection succeeds when the selected frame lies in
// the annotated interval; a miss is measured by its signed distance to the nearest bound, in
// frames (thesis table B.1) and as a percentage of the footage length (table 5.1).

#include <cstdint>
#include <vector>

namespace tb::eval {

struct PoseHit {
  bool hit = false;
  bool selected = true;  // false: the selection failed (no frame): a miss without a distance
  std::int64_t distance_frames = 0;  // selected - nearest bound; 0 for a hit
  double distance_pct = 0.0;         // |distance| / footage frames * 100
};

// The record of a patient whose selection failed: it counts against the success rate.
inline PoseHit no_selection() {
  PoseHit h;
  h.selected = false;
  return h;
}

// Frame ids compared as integers; `footage_frames` is the recording's depth frame count.
PoseHit evaluate_pose(std::int64_t selected, std::int64_t first, std::int64_t last,
                      std::int64_t footage_frames);

// Wilson's score interval of a binomial proportion, `hits` of `n`, at the normal quantile `z`
// (1.96: 95 %), as fractions in [0, 1]. n = 0 gives [0, 1]. Unlike the normal approximation it
// stays inside [0, 1] and does not collapse to a point at 0 or n hits.
struct Proportion {
  double lo = 0.0, hi = 1.0;
};
Proportion wilson_interval(int hits, int n, double z = 1.959963984540054);

struct PoseRate {
  int patients = 0;  // evaluated selections
  int hits = 0;
  double success_rate_pct = 0.0;
  // 95 % Wilson interval of the success rate: with 23 patients a single pick moves the rate by
  // 4.3 points, so a rate is compared with another (the thesis's) through this interval.
  double success_ci95_lo_pct = 0.0, success_ci95_hi_pct = 100.0;
  double distance_error_mean_pct = 0.0;  // over the misses with a selected frame (0 without)
  double distance_error_std_pct = 0.0;   // population std over the misses, as thesis table 5.1
};

PoseRate summarise_poses(const std::vector<PoseHit>& hits);

}  // namespace tb::eval
