// 3D data generation steps (thesis §4.4) on analytic inputs.
#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "pipeline/cloud/color_depth.hpp"
#include "pipeline/cloud/depth_filters.hpp"
#include "pipeline/cloud/outlier_removal.hpp"
#include "pipeline/cloud/point_cloud.hpp"

namespace tb::cloud {
namespace {

cv::Mat noisy_step(double sigma_mm) {
  std::mt19937 g(7);
  std::normal_distribution<double> n(0.0, sigma_mm);
  cv::Mat d(120, 160, CV_16UC1);
  for (int y = 0; y < d.rows; ++y) {
    for (int x = 0; x < d.cols; ++x)
      d.at<std::uint16_t>(y, x) =
          static_cast<std::uint16_t>(std::lround((x < 80 ? 900 : 1000) + n(g)));
  }
  return d;
}

double column_std(const cv::Mat& d, int x) {
  cv::Scalar mean, std;
  cv::meanStdDev(d.col(x).rowRange(10, d.rows - 10), mean, std);
  return std[0];
}

TEST(Bilateral, KeepsAStepEdgeAndSmoothsTheFlats) {
  const cv::Mat in = noisy_step(2.0);
  const cv::Mat out = bilateral_filter_depth(in, BilateralParams{});
  // Range sigma 0.1 of the 100 mm span = 10 mm: the other side of the step (100 mm away) gets a
  // weight of exp(-50), so the pixels beside the edge keep their own side's depth.
  EXPECT_NEAR(cv::mean(out.col(79).rowRange(10, 110))[0], 900.0, 1.0);
  EXPECT_NEAR(cv::mean(out.col(80).rowRange(10, 110))[0], 1000.0, 1.0);
  EXPECT_LT(column_std(out, 40), 0.5 * column_std(in, 40));  // noise at least halved on the flats
}

TEST(Bilateral, InvalidPixelsNeitherSpreadNorAreAveragedIn) {
  cv::Mat in(50, 50, CV_16UC1, cv::Scalar(900));
  in(cv::Rect(20, 20, 5, 5)).setTo(0);
  const cv::Mat out = bilateral_filter_depth(in, BilateralParams{});
  EXPECT_EQ(cv::countNonZero(out == 0), 25);      // the hole stays a hole, no larger
  EXPECT_EQ(out.at<std::uint16_t>(19, 22), 900);  // its neighbours are not pulled towards 0
  EXPECT_EQ(out.at<std::uint16_t>(22, 25), 900);
}

TEST(Closing, FillsASmallHoleAndNeverReaddsRemovedPixels) {
  cv::Mat keep = cv::Mat::zeros(100, 100, CV_8UC1);
  keep(cv::Rect(20, 20, 60, 60)).setTo(255);
  keep(cv::Rect(48, 20, 4, 10)).setTo(0);  // a notch the segmentation cut away
  cv::Mat depth = cv::Mat::zeros(100, 100, CV_16UC1);
  depth.setTo(850, keep);
  cv::circle(depth, {50, 50}, 3, cv::Scalar(0), -1);  // a hole of radius 3 px
  const cv::Mat out = close_depth_holes(depth, keep, ClosingParams{});
  EXPECT_EQ(cv::countNonZero(out(cv::Rect(46, 46, 9, 9)) == 0), 0);  // closed ...
  EXPECT_EQ(out.at<std::uint16_t>(50, 50), 850);                 // ... with the neighbours' depth
  EXPECT_EQ(cv::countNonZero(out(cv::Rect(48, 20, 4, 10))), 0);  // the notch stays removed
  EXPECT_EQ(cv::countNonZero(out), cv::countNonZero(keep));
}

TEST(BackProjection, APlaneAt900mm) {
  const io::Calibration calib = io::kinect_v1_default_calibration();
  const cv::Mat depth(calib.depth.height, calib.depth.width, CV_16UC1, cv::Scalar(900));
  cv::Mat mask = cv::Mat::zeros(depth.size(), CV_8UC1);
  mask(cv::Rect(300, 220, 40, 40)).setTo(255);
  const ViewCloud c = back_project(depth, mask, calib);
  ASSERT_EQ(c.size(), 1600u);
  for (const auto& p : c.points) EXPECT_FLOAT_EQ(p.z(), 900.0f);
  // The patch around the principal point lies around the optical axis; its width is 40 px at
  // 900 mm / fx.
  EXPECT_NEAR(c.centroid().x(), (319.5 - calib.depth.cx) * 900.0 / calib.depth.fx, 1.0);
  float lo = 1e9f, hi = -1e9f;
  for (const auto& p : c.points) lo = std::min(lo, p.x()), hi = std::max(hi, p.x());
  EXPECT_NEAR(hi - lo, 39.0 * 900.0 / calib.depth.fx, 0.5);
}

TEST(ColorAlignment, EveryValidDepthPixelGetsTheColorOfItsPoint) {
  const io::Calibration calib = io::kinect_v1_default_calibration();
  const cv::Mat depth(calib.depth.height, calib.depth.width, CV_16UC1, cv::Scalar(1000));
  cv::Mat color(calib.color.height, calib.color.width, CV_8UC3, cv::Scalar(30, 60, 90));
  cv::Mat valid;
  const cv::Mat aligned = align_color_to_depth(depth, color, calib, &valid);
  // Most of a plane at 1 m is seen by both cameras; those pixels carry the (uniform) color.
  EXPECT_GT(cv::countNonZero(valid), static_cast<int>(0.8 * depth.total()));
  EXPECT_EQ(aligned.at<cv::Vec3b>(240, 320), cv::Vec3b(30, 60, 90));
}

TEST(GrabCut, TrimsAMaskRimThatIsBackgroundInColor) {
  cv::Mat color(240, 320, CV_8UC3, cv::Scalar(200, 160, 120));  // light-blue wall (BGR)
  cv::Mat body = cv::Mat::zeros(color.size(), CV_8UC1);
  cv::ellipse(body, {160, 120}, {60, 90}, 0, 0, 360, cv::Scalar(255), -1);
  color.setTo(cv::Scalar(120, 150, 210), body);  // skin
  cv::Mat rim;
  cv::dilate(
      body, rim,
      cv::getStructuringElement(cv::MORPH_ELLIPSE, {13, 13}));  // the depth mask is 6 px too wide
  const cv::Mat refined = grabcut_refine(color, rim, GrabCutParams{});
  const int extra_before = cv::countNonZero(rim & ~body),
            extra_after = cv::countNonZero(refined & ~body);
  EXPECT_LT(extra_after, extra_before / 10);
  EXPECT_GT(cv::countNonZero(refined & body), static_cast<int>(0.98 * cv::countNonZero(body)));
}

TEST(OutlierRemoval, ThesisThresholdRemovesIsolatedPointsOnly) {
  ViewCloud c;
  // A 30 x 45 cm patch at 1.5 mm spacing, as a Kinect sees a torso at 0.8 m (60,000 points).
  for (int y = 0; y < 300; ++y) {
    for (int x = 0; x < 200; ++x) c.points.emplace_back(1.5f * x, 1.5f * y, 900.0f);
  }
  const std::size_t plane = c.size();
  for (int i = 0; i < 5; ++i)
    c.points.emplace_back(100.0f + 10.0f * i, 100.0f, 960.0f + 15.0f * i);  // flying pixels
  OutlierStats st;
  const std::vector<bool> keep = statistical_outliers_keep(c, OutlierParams{}, &st);
  for (std::size_t i = plane; i < c.size(); ++i) EXPECT_FALSE(keep[i]) << i;
  std::size_t kept_plane = 0;
  for (std::size_t i = 0; i < plane; ++i) kept_plane += keep[i];
  // Only the patch's corners, whose neighbours all lie on one side, go with the outliers (48 of
  // 60,000 points here): the filter "cleans the irregular edges" as the thesis says.
  EXPECT_GE(kept_plane, plane - 60);
  EXPECT_EQ(st.removed, 5 + plane - kept_plane);
  // A rectangle's RMS radius is sqrt((a^2 + b^2) / 12): 0.05 of it (7.8 mm) is above the mean
  // distance to 100 neighbours on this grid (about 5.6 mm), so the patch is kept whole.
  EXPECT_NEAR(st.spread_mm, std::sqrt((298.5 * 298.5 + 448.5 * 448.5) / 12.0), 2.0);
  EXPECT_LT(st.mean_knn_mm, 0.05 * st.spread_mm);
  OutlierParams segment;
  segment.k = 25;
  const std::vector<bool> keep25 = statistical_outliers_keep(c, segment);
  for (std::size_t i = plane; i < c.size(); ++i) EXPECT_FALSE(keep25[i]) << i;
  EXPECT_LE(std::count(keep25.begin(), keep25.end(), false), 65);
}

}  // namespace
}  // namespace tb::cloud
