// The synthetic turn: monotone, between its two lateral ends, and uneven by a known amount.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ground_truth/motion.hpp"
#include "ground_truth/rng.hpp"

namespace tb::gt {
namespace {

constexpr double kFrameS = 1.0 / 15.0;  // the generator's depth rate

TEST(Motion, TurnsMonotonicallyFromOneLateralEndToTheOther) {
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    Rng rng(seed);
    const double duration = rng.uniform(17.0, 45.0);
    const Motion m(sample_motion(rng, duration), 900.0);
    double last = m.yaw_deg(0.0);
    EXPECT_NEAR(last, m.params().yaw_start_deg, 1e-9);
    for (double t = kFrameS; t <= duration; t += kFrameS) {
      const double y = m.yaw_deg(t);
      ASSERT_GE(y, last - 1e-9) << "seed " << seed << " turns back at " << t << " s";
      last = y;
    }
    EXPECT_NEAR(m.yaw_deg(duration), m.params().yaw_end_deg, 1e-6);
  }
}

// Time midpoint's |yaw| between the turn's first crossing of -c and of +c degrees.
double midpoint_yaw(const Motion& m, double duration, double c) {
  double ta = -1.0, tb = -1.0;
  for (double t = 0.0; t <= duration && tb < 0.0; t += kFrameS) {
    const double y = m.yaw_deg(t);
    if (ta < 0.0 && y >= -c) ta = t;
    if (y >= c) tb = t;
  }
  EXPECT_GE(ta, 0.0);
  EXPECT_GT(tb, ta);
  return std::abs(m.yaw_deg(0.5 * (ta + tb)));
}

// The thesis's frontal pose is the frame midway in time between the two crossings of the
// closest-region curve, which on the synthetic patients lie near ±45° of yaw: how uneven the
// turn is between them decides how often that frame leaves the annotated frontal interval
// (|yaw| <= 10°). Measured on 4000 turns (seeds 1000-4999): the midpoint's |yaw| has median
// 2.1°, 90th percentile 7.3°, and exceeds 10° in 3.7 % of them; on the 1000 here, 19.3 % exceed
// 5° and 2.6 % exceed 10°. The bounds below (standard error of a 3 % share over 1000 turns
// ~0.5 %) hold that difficulty: turns neither so even that the frontal pick is trivial nor so
// uneven that it misses often. The thesis missed 1 frontal pose in 46 patients.
// The same turns between ±25° crossings (the thesis's "average rotation difference between
// lateral and frontal poses", §4.5, which sets its pre-rotation): the midpoint exceeds 10° in
// 0.4 % of the 1000 (0.6 % of the 4000), so the frontal pick is several times harder on the
// synthetic patients, whose crossings lie 1.8 times as far out (at 45-46° on average), than
// between the thesis's views.
TEST(Motion, TheTurnIsUnevenBetweenTheTwoObliqueViewsByAKnownAmount) {
  const int n = 1000;
  int beyond5 = 0, beyond10 = 0, beyond10_at25 = 0;
  for (int i = 0; i < n; ++i) {
    Rng rng(static_cast<std::uint64_t>(1000 + i));
    const double duration = rng.uniform(17.0, 45.0);
    const Motion m(sample_motion(rng, duration), 900.0);
    const double mid = midpoint_yaw(m, duration, 45.0);
    beyond5 += mid > 5.0;
    beyond10 += mid > 10.0;
    beyond10_at25 += midpoint_yaw(m, duration, 25.0) > 10.0;
  }
  RecordProperty("beyond_5_deg_pct", std::to_string(100.0 * beyond5 / n));
  RecordProperty("beyond_10_deg_pct", std::to_string(100.0 * beyond10 / n));
  RecordProperty("beyond_10_deg_pct_between_25_deg_crossings",
                 std::to_string(100.0 * beyond10_at25 / n));
  EXPECT_GE(beyond10, 15);  // >= 1.5 %: some frontal picks miss, as some of the thesis's could
  EXPECT_LE(beyond10, 70);  // <= 7 %
  EXPECT_GE(beyond5, 100);  // the turn is not even: >= 10 % of midpoints beyond 5°
  // Half the span, well under half the misses: the error of a time midpoint grows with the
  // yaw it spans.
  EXPECT_LT(2 * beyond10_at25, beyond10);
}

}  // namespace
}  // namespace tb::gt
