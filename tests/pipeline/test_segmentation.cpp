// Segmentation steps (thesis §4.3) on drawn inputs with known answers.
#include <gtest/gtest.h>

#include <tuple>

#include "pipeline/segmentation/arms.hpp"
#include "pipeline/segmentation/segmentation.hpp"
#include "pipeline/segmentation/torso_limits.hpp"
#include "pipeline/segmentation/vertical_cut.hpp"

namespace tb::seg {
namespace {

TEST(TopLimit, FirstRowReachingHalfTheWidestRow) {
  cv::Mat m = cv::Mat::zeros(300, 400, CV_8UC1);
  m(cv::Rect(180, 0, 40, 40)).setTo(255);     // head, 40 px wide
  m(cv::Rect(170, 40, 60, 20)).setTo(255);    // neck flaring: 60 px
  m(cv::Rect(100, 60, 99, 10)).setTo(255);    // shoulders: 99 px, just under half of 200
  m(cv::Rect(100, 70, 100, 10)).setTo(255);   // 100 px: exactly half
  m(cv::Rect(100, 80, 200, 220)).setTo(255);  // torso and arms, 200 px
  EXPECT_EQ(top_limit(m), 70);
  // The neck out of the frame: the first row already qualifies.
  EXPECT_EQ(top_limit(m.rowRange(80, 300).clone()), 0);
  EXPECT_EQ(top_limit(cv::Mat::zeros(10, 10, CV_8UC1)), -1);
}

TEST(BottomLimit, FindsTheLowerPoleOfABreast) {
  // A flat torso at 900 mm, arms at 1000 mm (beyond the foreground mean, so left out), and a
  // breast whose depth comes 40 mm nearer from row 120 to 190 and recedes steeply to row 210.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(150, 40, 340, 440)).setTo(1000);
  d(cv::Rect(200, 40, 240, 440)).setTo(900);
  for (int y = 120; y < 210; ++y) {
    const double t = y < 190 ? (y - 120) / 70.0 : (210 - y) / 20.0;
    d(cv::Rect(240, y, 160, 1)).setTo(static_cast<int>(900 - 40 * t));
  }
  cv::Mat fg = d < 2000;
  const BottomLimit bl = bottom_limit(d, fg, 40, 580.0, BottomLimitParams{});
  ASSERT_GE(bl.row, 0);
  // The receding ramp (2 mm per row) fills the 21-row window between rows 190 and 210.
  EXPECT_GE(bl.row, 190);
  EXPECT_LE(bl.row, 210);
  EXPECT_NEAR(bl.slope.at<float>(200, 300), 2.0f, 0.1f);
  // Window: 350 mm below TL at the foreground's mean depth (~950 mm) is ~214 rows: row 300 is
  // beyond it and never searched.
  EXPECT_EQ(bl.projection[300], 0);
}

TEST(BottomLimit, SearchWindowScalesWithDepthAndFocalLength) {
  BottomLimitParams p;
  p.search_below_top_mm = 350.0;
  // 350 mm at 1000 mm seen with f = 580 px: 203 rows below TL.
  EXPECT_EQ(search_window(480, 100, 1000.0, 580.0, p), std::make_pair(100, 303));
  // Twice as far: half the rows.
  EXPECT_EQ(search_window(480, 100, 2000.0, 580.0, p), std::make_pair(100, 202));
  // Clipped to the image.
  EXPECT_EQ(search_window(480, 400, 1000.0, 580.0, p), std::make_pair(400, 480));
  // 0: the thesis's window, the top half.
  p.search_below_top_mm = 0.0;
  EXPECT_EQ(search_window(480, 100, 1000.0, 580.0, p), std::make_pair(100, 240));
  p.search_below_top_mm = 350.0;
  EXPECT_THROW(search_window(480, 100, 1000.0, 0.0, p), std::invalid_argument);
  p.search_below_top_mm = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(BottomLimit, FoundBelowTheImageMiddleWhenTheHeadIsInView) {
  // The same breast drawn 200 rows lower (shoulders at row 240): the thesis's top-half window
  // sees none of it; the window below TL finds it.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(150, 240, 340, 240)).setTo(1000);
  d(cv::Rect(200, 240, 240, 240)).setTo(900);
  for (int y = 320; y < 410; ++y) {
    const double t = y < 390 ? (y - 320) / 70.0 : (410 - y) / 20.0;
    d(cv::Rect(240, y, 160, 1)).setTo(static_cast<int>(900 - 40 * t));
  }
  const cv::Mat fg = d < 2000;
  const BottomLimit bl = bottom_limit(d, fg, 240, 580.0, BottomLimitParams{});
  EXPECT_GE(bl.row, 390);
  EXPECT_LE(bl.row, 410);
  BottomLimitParams thesis;
  thesis.search_below_top_mm = 0.0;
  thesis.fallback_below_top_mm = 0.0;
  EXPECT_EQ(bottom_limit(d, fg, 240, 580.0, thesis).row, -1);
  // With the fallback, BL is placed 190 mm below TL at the mean depth (~950 mm: 116 rows).
  thesis.fallback_below_top_mm = 190.0;
  const BottomLimit fallback = bottom_limit(d, fg, 240, 580.0, thesis);
  EXPECT_TRUE(fallback.estimated);
  EXPECT_NEAR(fallback.row, 240 + 116, 3);
}

TEST(BottomLimit, MovesFromTheMaximumToTheEndOfTheLowerPolesBand) {
  // A projection that peaks and then decays: rows whose count stays >= 30 % of the peak belong
  // to the band. Built from a breast whose lower pole steepens towards the fold.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(200, 40, 240, 440)).setTo(900);
  // Three strips of the lower pole, 160, 80 and 20 columns wide, ending at rows 190, 200, 210.
  for (const auto& [x0, w, end] :
       {std::tuple{240, 160, 190}, std::tuple{280, 80, 200}, std::tuple{310, 20, 210}}) {
    for (int y = 100; y < end + 30; ++y) {
      const double t = y < end ? (y - 100.0) / (end - 100.0) : 1.0 - (y - end) / 30.0;
      d(cv::Rect(x0, y, w, 1)).setTo(static_cast<int>(900 - 40 * t));
    }
  }
  const cv::Mat fg = d < 2000;
  BottomLimitParams at_max;
  at_max.fold_band_fraction = 0.0;
  const BottomLimit peak = bottom_limit(d, fg, 40, 580.0, at_max);
  const BottomLimit band = bottom_limit(d, fg, 40, 580.0, BottomLimitParams{});
  ASSERT_GE(peak.row, 0);
  const int top_count = peak.projection[static_cast<std::size_t>(peak.row)];
  // The band's end: the last row after which the count falls below 30 % of the peak.
  EXPECT_GT(band.row, peak.row);
  EXPECT_GE(band.projection[static_cast<std::size_t>(band.row)], 0.3 * top_count);
  EXPECT_LT(band.projection[static_cast<std::size_t>(band.row) + 1], 0.3 * top_count);
}

TEST(LateralEdge, CarriedUpFromTheGapBelowTheBandWithABoundedSlope) {
  // A lateral view: torso at 900 mm (columns 250..449), the near arm on its left lying on it
  // without a depth step down to row 300, then a gap (background) between arm and torso whose
  // torso side is slanted (a hand on the hip): x = 250 + (y - 300) / 2 on rows 300..399.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(180, 100, 270, 380)).setTo(900);
  for (int y = 300; y < 400; ++y) d(cv::Rect(180, y, 70 + (y - 300) / 2, 1)).setTo(2500);
  d(cv::Rect(180, 300, 40, 100)).setTo(905);  // the forearm beyond the gap
  const cv::Mat mask = d < 2000;
  EdgeParams p;
  p.any_sign = true;
  p.min_jump_mm = p.lateral_min_jump_mm;
  // Band [150, 299]: the vertical default puts the edge at the gap edge's mean column (~275)
  // on every band row.
  const TorsoEdge vertical = find_lateral_torso_edge(d, mask, Side::Left, 350, 150, 299, p);
  ASSERT_TRUE(vertical.found);
  EXPECT_EQ(vertical.top_row, 150);
  EXPECT_EQ(vertical.bottom_row, 299);
  EXPECT_NEAR(vertical.x[150], 275, 4);
  EXPECT_EQ(vertical.x[150], vertical.x[299]);
  // Unbounded, the fitted slope (1/2 column per row) is carried up: 75 columns further out at
  // the band's top than at its bottom.
  p.lateral_edge_max_slope = 10.0;
  const TorsoEdge fitted = find_lateral_torso_edge(d, mask, Side::Left, 350, 150, 299, p);
  ASSERT_TRUE(fitted.found);
  EXPECT_NEAR(fitted.x[299] - fitted.x[150], 75, 4);
  p.lateral_edge_max_slope = -1.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(LateralArmSide, FromTheViewOrFromTheNearerHalf) {
  // The torso's image-right half is nearer (an elbow pointing back makes the left half far).
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(200, 100, 120, 380)).setTo(1000);
  d(cv::Rect(320, 100, 120, 380)).setTo(900);
  SegmentationParams p;
  // The right view shows the patient's back on the image's left: the near arm covers that edge.
  EXPECT_EQ(segment_lateral(d, LateralView::Right, 150, 300, p).arm_side, Side::Left);
  EXPECT_EQ(segment_lateral(d, LateralView::Left, 150, 300, p).arm_side, Side::Right);
  p.lateral_arm_side = SegmentationParams::ArmSide::Nearer;
  EXPECT_EQ(segment_lateral(d, LateralView::Right, 150, 300, p).arm_side, Side::Right);
  EXPECT_EQ(segment_lateral(d, LateralView::Left, 150, 300, p).arm_side, Side::Right);
}

TEST(RegionGrowing, FollowsADrawnEdgeAndNothingElse) {
  cv::Mat c = cv::Mat::zeros(200, 200, CV_8UC1);
  c(cv::Rect(100, 50, 1, 101)).setTo(255);  // a vertical edge, 101 px
  for (int i = 0; i < 30; ++i)
    c.at<std::uint8_t>(150 + i, 100 - i) = 255;  // continuing diagonally (8-connected)
  c(cv::Rect(20, 20, 10, 10)).setTo(255);        // a separate blob
  const cv::Mat r = grow_region(c, {100, 100});
  EXPECT_EQ(cv::countNonZero(r), 101 + 29);  // (100, 150) is shared by both strokes
  EXPECT_EQ(r.at<std::uint8_t>(25, 25), 0);
  EXPECT_EQ(cv::countNonZero(grow_region(c, {5, 5})),
            0);  // a seed off the candidates grows nothing
}

TEST(ArmRemoval, EdgeBetweenTorsoAndArmsAndTheCuts) {
  // Torso at 900 mm (columns 200..439), arms just behind it at 1000 mm on both sides.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(140, 50, 360, 300)).setTo(1000);
  d(cv::Rect(200, 50, 240, 300)).setTo(900);
  const cv::Mat mask = d < 2000;
  const TorsoEdge l = find_torso_edge(d, mask, Side::Left, 320, 200, 100, 300, EdgeParams{});
  const TorsoEdge r = find_torso_edge(d, mask, Side::Right, 320, 200, 100, 300, EdgeParams{});
  ASSERT_TRUE(l.found);
  ASSERT_TRUE(r.found);
  EXPECT_EQ(l.top_row, 99);  // the dilated edge reaches one row above the searched rows
  EXPECT_NEAR(l.x[200], 199, 1);
  EXPECT_NEAR(r.x[200], 440, 1);
  cv::Mat m = mask.clone();
  remove_beyond_edge(m, l, Side::Left, 100, 300, true);
  remove_beyond_edge(m, r, Side::Right, 100, 300, true);
  EXPECT_EQ(m.at<std::uint8_t>(200, 150), 0);  // arm removed
  EXPECT_EQ(m.at<std::uint8_t>(200, 480), 0);
  EXPECT_EQ(m.at<std::uint8_t>(200, 320), 255);  // torso kept
  EXPECT_EQ(m.at<std::uint8_t>(200, 202), 255);
  // Above the top end, the 45° line rising outward: 10 rows up, 10 columns out.
  cv::Mat o = mask.clone();
  oblique_cut(o, l, Side::Left);
  const int x0 = l.x[static_cast<std::size_t>(l.top_row)];
  EXPECT_EQ(o.at<std::uint8_t>(l.top_row - 10, x0 - 10), 0);
  EXPECT_EQ(o.at<std::uint8_t>(l.top_row - 10, x0 - 9), 255);
  EXPECT_EQ(o.at<std::uint8_t>(l.top_row + 10, x0 - 30), 255);  // below the top end: untouched
}

TEST(VerticalCut, KeepsTheSideTheViewSees) {
  std::vector<Eigen::Vector3f> right_view = {{10, 0, 0}, {30, 0, 0}, {-5, 0, 0}, {50, 0, 0}};
  EXPECT_EQ(vertical_cut(right_view, 0.0), (std::vector<bool>{true, true, false, true}));
  std::vector<Eigen::Vector3f> left_view = {{-10, 0, 0}, {-30, 0, 0}, {5, 0, 0}};
  EXPECT_EQ(vertical_cut(left_view, 0.0), (std::vector<bool>{true, true, false}));
  EXPECT_DOUBLE_EQ(mean_x(right_view), 85.0 / 4.0);
}

}  // namespace
}  // namespace tb::seg
