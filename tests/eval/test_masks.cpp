// Segmentation and pose metrics (thesis §5.1-5.2) on hand-computed cases.
#include <gtest/gtest.h>

#include "eval/masks.hpp"
#include "eval/pose_hits.hpp"

namespace tb::eval {
namespace {

TEST(Masks, JaccardDiceAndMissingAreaOfShiftedSquares) {
  cv::Mat a = cv::Mat::zeros(50, 50, CV_8UC1), b = a.clone();
  a(cv::Rect(10, 10, 10, 10)).setTo(255);  // manual: 100 px
  b(cv::Rect(15, 10, 10, 10)).setTo(255);  // automatic: 100 px, 50 in common
  const MaskScores s = compare_masks(a, b);
  EXPECT_DOUBLE_EQ(s.jaccard, 50.0 / 150.0);
  EXPECT_DOUBLE_EQ(s.dice, 100.0 / 200.0);
  EXPECT_DOUBLE_EQ(s.missing_pct, 50.0);
  // The automatic mask inside the manual one: nothing extra, a quarter missing.
  cv::Mat inner = cv::Mat::zeros(50, 50, CV_8UC1);
  inner(cv::Rect(10, 10, 10, 5)).setTo(255);
  inner(cv::Rect(10, 15, 5, 5)).setTo(255);
  const MaskScores t = compare_masks(a, inner);
  EXPECT_DOUBLE_EQ(t.jaccard, 0.75);
  EXPECT_DOUBLE_EQ(t.dice, 150.0 / 175.0);
  EXPECT_DOUBLE_EQ(t.missing_pct, 25.0);
  EXPECT_DOUBLE_EQ(compare_masks(a, a).jaccard, 1.0);
  EXPECT_DOUBLE_EQ(compare_masks(inner * 0, inner * 0).dice, 1.0);
  EXPECT_THROW(compare_masks(a, cv::Mat::zeros(10, 10, CV_8UC1)), std::invalid_argument);
}

TEST(PoseHits, HitsMissesAndTheirDistance) {
  EXPECT_TRUE(evaluate_pose(15, 10, 20, 100).hit);
  EXPECT_TRUE(evaluate_pose(10, 10, 20, 100).hit);  // bounds included
  const PoseHit late = evaluate_pose(25, 10, 20, 200);
  EXPECT_FALSE(late.hit);
  EXPECT_EQ(late.distance_frames, 5);
  EXPECT_DOUBLE_EQ(late.distance_pct, 2.5);
  EXPECT_EQ(evaluate_pose(4, 10, 20, 200).distance_frames, -6);
}

TEST(PoseHits, WilsonIntervalOfTheSuccessRate) {
  // Closed form (Wilson 1927) at z = 1.96. 0 of 10: [0, 27.75 %], the textbook case where the
  // normal approximation gives the empty [0, 0]; 23 of 23 likewise does not collapse to 100 %.
  Proportion p = wilson_interval(0, 10);
  EXPECT_NEAR(p.lo, 0.0, 1e-12);
  EXPECT_NEAR(p.hi, 0.27753, 5e-5);
  p = wilson_interval(23, 23);
  EXPECT_NEAR(p.lo, 0.85688, 5e-5);
  EXPECT_NEAR(p.hi, 1.0, 1e-12);
  // 21 of 23 (91.3 %): [73.20, 97.58 %], which holds the thesis's 95.7 % (22 of 23).
  p = wilson_interval(21, 23);
  EXPECT_NEAR(p.lo, 0.73204, 5e-5);
  EXPECT_NEAR(p.hi, 0.97582, 5e-5);
  // Symmetric in hits and misses; no patients: no information.
  const Proportion q = wilson_interval(2, 23);
  EXPECT_NEAR(q.lo, 1.0 - p.hi, 1e-12);
  EXPECT_NEAR(q.hi, 1.0 - p.lo, 1e-12);
  p = wilson_interval(0, 0);
  EXPECT_EQ(p.lo, 0.0);
  EXPECT_EQ(p.hi, 1.0);
  // summarise_poses reports it in percent.
  std::vector<PoseHit> hits(21);
  for (auto& h : hits) h.hit = true;
  hits.push_back(evaluate_pose(5, 10, 20, 100));
  hits.push_back(no_selection());
  const PoseRate r = summarise_poses(hits);
  EXPECT_NEAR(r.success_ci95_lo_pct, 73.204, 5e-3);
  EXPECT_NEAR(r.success_ci95_hi_pct, 97.582, 5e-3);
}

TEST(PoseHits, RateAndErrorOverTheMissesAsThesisTable51) {
  // Thesis table B.1, right pose: misses of -61 (232 frames), -41 (314) and 4 (539) among 23
  // patients give table 5.1's 87.0 % and 13.4 ± 10.4 %.
  std::vector<PoseHit> hits(20);
  for (auto& h : hits) h.hit = true;
  hits.push_back(evaluate_pose(-61 + 100, 100, 120, 232));
  hits.push_back(evaluate_pose(-41 + 100, 100, 120, 314));
  hits.push_back(evaluate_pose(120 + 4, 100, 120, 539));
  const PoseRate r = summarise_poses(hits);
  EXPECT_EQ(r.patients, 23);
  EXPECT_NEAR(r.success_rate_pct, 87.0, 0.05);
  EXPECT_NEAR(r.distance_error_mean_pct, 13.4, 0.05);
  EXPECT_NEAR(r.distance_error_std_pct, 10.4, 0.05);
  // A patient whose selection failed lowers the rate but has no distance.
  hits.push_back(no_selection());
  const PoseRate f = summarise_poses(hits);
  EXPECT_EQ(f.patients, 24);
  EXPECT_NEAR(f.success_rate_pct, 100.0 * 20 / 24, 1e-9);
  EXPECT_NEAR(f.distance_error_mean_pct, 13.4, 0.05);
}

}  // namespace
}  // namespace tb::eval
