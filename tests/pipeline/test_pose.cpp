// Pose selection steps (thesis §4.2) on constructed inputs with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "pipeline/pose/foreground.hpp"
#include "pipeline/pose/kmeans1d.hpp"
#include "pipeline/pose/pose_selection.hpp"

namespace tb::pose {
namespace {

TEST(Otsu, SplitsABimodalImageBetweenItsModes) {
  cv::Mat img(100, 100, CV_8UC1);
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x)
      img.at<std::uint8_t>(y, x) =
          static_cast<std::uint8_t>(x < 40 ? 40 + (x + y) % 21 : 180 + (x * y) % 31);
  }
  const int t = otsu_threshold_u8(img);
  EXPECT_GE(t, 60);   // above every value of the dark mode (40..60)
  EXPECT_LT(t, 180);  // below every value of the bright mode (180..210)
  EXPECT_EQ(otsu_threshold_u8(cv::Mat(10, 10, CV_8UC1, cv::Scalar(7))), -1);  // one value: no split
}

TEST(KMeans1D, HistogramQuantileIsTheBinWhereTheRunningSumReachesIt) {
  // 50 + 30 + 20 values at bins 10, 50, 90: the median is at 10 (50 reach half of 100), the 0.6
  // quantile at 50, the 0.81 quantile at 90; a q beyond the total is never reached.
  std::vector<double> h(100, 0.0);
  h[10] = 50;
  h[50] = 30;
  h[90] = 20;
  EXPECT_EQ(histogram_quantile(h, 0.0, 100.0), 0u);
  EXPECT_EQ(histogram_quantile(h, 0.5, 100.0), 10u);
  EXPECT_EQ(histogram_quantile(h, 0.6, 100.0), 50u);
  EXPECT_EQ(histogram_quantile(h, 0.81, 100.0), 90u);
  EXPECT_EQ(histogram_quantile(h, 1.0, 100.0), 90u);
  EXPECT_EQ(histogram_quantile(h, 1.0, 101.0), h.size());
}

TEST(KMeans1D, FindsThreeSpikes) {
  std::vector<double> h(100, 0.0);
  h[10] = 50;
  h[50] = 30;
  h[90] = 20;
  const KMeans1D k = kmeans_histogram(h, 1000.0, 3);
  ASSERT_EQ(k.centers.size(), 3u);
  EXPECT_DOUBLE_EQ(k.centers[0], 1010.0);
  EXPECT_DOUBLE_EQ(k.centers[1], 1050.0);
  EXPECT_DOUBLE_EQ(k.centers[2], 1090.0);
  EXPECT_DOUBLE_EQ(k.boundaries[0], 1030.0);
  EXPECT_EQ(kmeans_histogram(h, 0.0, 5).centers.size(), 3u);  // no more classes than values
}

TEST(Smoothing, KeepsConstantsAndSpreadsAnImpulseAsAGaussian) {
  const auto c = gaussian_smooth(std::vector<double>(50, 3.0), 10.0);
  for (const double v : c) EXPECT_NEAR(v, 3.0, 1e-12);
  std::vector<double> impulse(101, 0.0);
  impulse[50] = 1.0;
  const auto g = gaussian_smooth(impulse, 10.0);
  EXPECT_NEAR(std::accumulate(g.begin(), g.end(), 0.0), 1.0, 1e-9);
  EXPECT_NEAR(g[50], 1.0 / (std::sqrt(2.0 * M_PI) * 10.0),
              2e-4);  // the truncated kernel is renormalised
  EXPECT_NEAR(g[40] / g[50], std::exp(-0.5), 1e-12);
  EXPECT_DOUBLE_EQ(g[45], g[55]);
}

// A wall at 2.5 m; a person (900 mm) with a nearer part (800 mm) of known size.
cv::Mat person_depth(int near_w, int near_h, int x0 = 200) {
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(x0, 100, 240, 380)).setTo(900);
  d(cv::Rect(x0 + 20, 150, near_w, near_h)).setTo(800);
  return d;
}

TEST(MeasureFrame, ClosestRegionAreaAndCentroid) {
  const FrameMeasure m = measure_frame(person_depth(100, 50), PoseParams{});
  EXPECT_TRUE(m.person);
  EXPECT_EQ(m.foreground_px, 240 * 380);
  EXPECT_EQ(m.closest_area_px, 100 * 50);
  EXPECT_NEAR(m.centroid_x, 200 + 119.5, 1e-9);
  EXPECT_EQ(m.left_border_rows + m.right_border_rows, 0);
  EXPECT_EQ(measure_frame(person_depth(100, 50, 400), PoseParams{}).right_border_rows, 380);
  EXPECT_FALSE(measure_frame(cv::Mat(480, 640, CV_16UC1, cv::Scalar(2500)), PoseParams{}).person);
  const FrameMeasure empty = measure_frame(cv::Mat::zeros(480, 640, CV_16UC1), PoseParams{});
  EXPECT_FALSE(empty.has_depth);
}

// A low camera sees the floor behind the patient in the bottom rows, nearer than the Otsu
// threshold between the patient and the wall: it reaches both side borders, and is not the
// patient leaving the frame. It lies beyond her depth span; with a span that takes it in, it
// is still a region apart from hers. A patient who does reach a border still does.
TEST(MeasureFrame, TheFloorInTheBottomCornersIsNotThePatientLeavingTheFrame) {
  auto scene = [](int x0) {
    cv::Mat d(480, 640, CV_16UC1, cv::Scalar(3200));
    d.rowRange(472, 480).setTo(1800);  // the floor, 0.9 m behind the patient
    d(cv::Rect(x0, 60, 240, 410)).setTo(900);
    return d;
  };
  const cv::Mat centred = scene(200);
  const DepthSplit split = otsu_depth_split(depth_histogram_mm(centred), 256);
  ASSERT_GE(split.limit_mm, 1800);  // the floor is in the Otsu foreground: the case to handle
  const FrameMeasure m = measure_frame(centred, PoseParams{});
  EXPECT_EQ(m.left_border_rows + m.right_border_rows, 0);
  EXPECT_EQ(m.person_rows, 410);
  EXPECT_EQ(measure_frame(scene(400), PoseParams{}).right_border_rows, 410);
  PoseParams loose;
  loose.person_depth_span_mm = 1000.0;  // a span that takes the floor in
  const FrameMeasure l = measure_frame(centred, loose);
  EXPECT_EQ(l.left_border_rows + l.right_border_rows, 0);
  EXPECT_EQ(l.person_rows, 410);
  loose.person_depth_span_mm = 0.0;
  EXPECT_THROW(loose.validate(), std::invalid_argument);
}

// The thesis's pose selection (§4.2): the closest-class area crossing its mean, the frontal pose
// midway, Left by the centroid nearer the right border.
PoseParams thesis_params() {
  PoseParams p;
  p.criterion = PoseCriterion::ClosestClass;
  p.frontal_rule = FrontalRule::Midpoint;
  p.left_view_side = LeftViewSide::Right;
  return p;
}

// A turn: small areas at the lateral ends, large in the middle; the centroid drifts right to left.
std::vector<FrameMeasure> turn(std::size_t n) {
  std::vector<FrameMeasure> ms(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / static_cast<double>(n - 1);
    ms[i].has_depth = ms[i].person = true;
    ms[i].closest_area_px =
        static_cast<int>(10000 + 50000 * std::exp(-std::pow((t - 0.5) / 0.2, 2)));
    ms[i].centroid_x = 400.0 - 100.0 * t;
  }
  return ms;
}

TEST(SelectPoses, CrossingsAreTheLateralsAndTheFrontalIsBetween) {
  const auto ms = turn(301);
  const PoseSelection s = select_poses(ms, thesis_params());
  ASSERT_TRUE(s.ok()) << s.message;
  // The symmetric curve crosses its mean at the same distance before and after the middle.
  EXPECT_NEAR(static_cast<double>(s.crossings[0] + s.crossings[1]), 300.0, 1.0);
  EXPECT_NEAR(static_cast<double>(s.index[1]), 150.0, 1.0);
  EXPECT_GT(s.crossings[0], 60u);
  EXPECT_LT(s.crossings[0], 120u);
  // The first crossing has the larger centroid (nearer the right border): Left by the thesis's
  // rule.
  EXPECT_EQ(s.index[0], s.crossings[0]);
  EXPECT_EQ(s.index[2], s.crossings[1]);
  PoseParams other = thesis_params();
  other.left_view_side = LeftViewSide::Left;
  const PoseSelection o = select_poses(ms, other);
  EXPECT_EQ(o.index[0], s.crossings[1]);
  ASSERT_EQ(s.smoothed.size(), ms.size());
  EXPECT_GT(s.mean, 10000.0);
}

TEST(SelectPoses, EachBadInputHasItsStatus) {
  PoseParams fixed = thesis_params();
  fixed.adapt_sigma = false;
  EXPECT_EQ(select_poses(turn(40), fixed).status,
            PoseStatus::TooFewFrames);  // needs 61 at sigma 10
  const PoseParams p = thesis_params();
  EXPECT_EQ(select_poses(turn(12), p).status, PoseStatus::TooFewFrames);  // 13 at sigma 2
  std::vector<FrameMeasure> invalid(100);
  EXPECT_EQ(select_poses(invalid, p).status, PoseStatus::AllInvalid);
  for (auto& m : invalid) m.has_depth = true;
  EXPECT_EQ(select_poses(invalid, p).status, PoseStatus::NoPerson);
  auto rising = turn(200);
  for (std::size_t i = 0; i < rising.size(); ++i)
    rising[i].closest_area_px = 1000 + static_cast<int>(i * i);
  // A monotonic curve crosses its mean once.
  EXPECT_EQ(select_poses(rising, p).status, PoseStatus::NoCrossing);
  PoseParams bad;
  bad.kmeans_classes = 1;
  EXPECT_THROW(select_poses(turn(301), bad), std::invalid_argument);
  bad = PoseParams{};
  bad.lateral_level = 1.0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

// Too short for sigma 10 (61 frames): the largest sigma whose kernel fits, and said.
TEST(SelectPoses, AShortRecordingIsSmoothedWithTheLargestSigmaThatFits) {
  const PoseSelection s = select_poses(turn(40), thesis_params());
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_DOUBLE_EQ(s.sigma_frames, 19.0 / 3.0);  // 2 * ceil(3 * 19/3) + 1 = 39 <= 40
  EXPECT_NEAR(static_cast<double>(s.index[1]), 19.5, 1.0);
  EXPECT_DOUBLE_EQ(select_poses(turn(301), thesis_params()).sigma_frames, 10.0);
  EXPECT_DOUBLE_EQ(PoseParams{}.sigma_for(61), 10.0);
  EXPECT_DOUBLE_EQ(PoseParams{}.sigma_for(60), 29.0 / 3.0);
}

// The frontal frame's region reaches a side border: on a few rows (a hand) it is within the
// tolerance; on many (her torso) the selection fails, naming the border and the rows.
TEST(SelectPoses, OutOfFrameHasATolerance) {
  auto ms = turn(301);
  for (auto& m : ms) m.person_rows = 400;
  for (std::size_t i = 140; i <= 160; ++i) ms[i].left_border_rows = 30;  // 7.5 %
  EXPECT_TRUE(select_poses(ms, thesis_params()).ok());
  for (std::size_t i = 140; i <= 160; ++i) ms[i].right_border_rows = 200;  // 50 %
  const PoseSelection s = select_poses(ms, thesis_params());
  EXPECT_EQ(s.status, PoseStatus::OutOfFrame);
  EXPECT_NE(s.message.find("right image border on 200 of her 400 rows (50 %"), std::string::npos)
      << s.message;
  PoseParams lax = thesis_params();
  lax.out_of_frame_tolerance_pct = 60.0;
  EXPECT_TRUE(select_poses(ms, lax).ok());
}

// A turn from yaw -90 to +90 degrees seen as the silhouette width of an elliptic torso (half
// axes 1 and 0.6: width sqrt(cos^2 + 0.36 sin^2) at yaw theta) and its depth slope (falling
// towards the image's right when her left side faces the camera, yaw < 0), with an uneven speed:
// twice as fast in the first half. The closest-class area is inverted, as with hanging arms.
std::vector<FrameMeasure> width_turn(std::size_t n, std::vector<double>& yaw) {
  std::vector<FrameMeasure> ms(n);
  yaw.assign(n, 0.0);
  const std::size_t half = n / 3;  // the first half of the turn in a third of the frames
  for (std::size_t i = 0; i < n; ++i) {
    const double t =
        i < half ? 0.5 * static_cast<double>(i) / static_cast<double>(half)
                 : 0.5 + 0.5 * static_cast<double>(i - half) / static_cast<double>(n - 1 - half);
    const double th = (-90.0 + 180.0 * t) * M_PI / 180.0;
    yaw[i] = th * 180.0 / M_PI;
    ms[i].has_depth = ms[i].person = true;
    ms[i].width_px_at_1m =
        300.0 * std::sqrt(std::cos(th) * std::cos(th) + 0.36 * std::sin(th) * std::sin(th));
    ms[i].depth_slope_mm_per_px = 0.8 * std::sin(th);
    ms[i].closest_area_px = static_cast<int>(10000 + 30000 * std::abs(std::sin(th)));
    ms[i].centroid_x = 320.0;
    ms[i].person_rows = 400;
  }
  return ms;
}

TEST(SelectPoses, TheSilhouetteWidthFindsThePosesWhateverTheArmsDo) {
  std::vector<double> yaw;
  const auto ms = width_turn(400, yaw);
  PoseParams level;
  level.frontal_rule = FrontalRule::Level;
  const PoseSelection s = select_poses(ms, level);
  ASSERT_TRUE(s.ok()) << s.message;
  // Level 0.72 of the range of sqrt(cos^2 + 0.36 sin^2): 0.6 + 0.72 * 0.4 = 0.888, at
  // sin^2 = (1 - 0.888^2) / 0.64, |yaw| = 36.1 deg; the smoothing moves it by a little.
  EXPECT_NEAR(yaw[s.index[0]], -36.1, 2.0);
  EXPECT_NEAR(yaw[s.index[2]], 36.1, 2.0);
  // Level 0.9: |yaw| 21.6 deg, reached at frames 101 (0.677 deg a frame) and 197 (0.338 deg a
  // frame); their midpoint, frame 149, is at yaw 5.4 deg. The lateral frames' midpoint (frames
  // 79.6 and 239.8) is at 9.0 deg: the nearer the two crossings, the less an uneven turn moves
  // the frontal pick. The smoothing (sigma 10) moves each by under a degree.
  EXPECT_NEAR(yaw[s.index[1]], 5.4, 1.0);
  PoseParams mid;
  mid.frontal_rule = FrontalRule::Midpoint;
  EXPECT_NEAR(yaw[select_poses(ms, mid).index[1]], 9.0, 1.0);
  // The depth slope changes sign at yaw 0 (within the smoothing's shift, 3 frames here).
  PoseParams sym;
  sym.frontal_rule = FrontalRule::Symmetry;
  EXPECT_NEAR(yaw[select_poses(ms, sym).index[1]], 0.0, 1.5);
  // Left is the view whose depth falls towards the image's right: the first here.
  EXPECT_LT(yaw[s.index[0]], 0.0);
  std::vector<FrameMeasure> reversed(ms.rbegin(), ms.rend());
  const PoseSelection r = select_poses(reversed, PoseParams{});
  ASSERT_TRUE(r.ok());
  EXPECT_LT(yaw[ms.size() - 1 - r.index[0]], 0.0);
}

// The yaw rule on the elliptic torso: the estimate follows the true yaw (the law is the
// width's own here; the light smoothing, 3 deg of turn, moves it by under a degree away from the
// ends), and the lateral picks land within half a frame's turn of 35 deg, for a long uneven turn
// and for a 50-frame one (3.6 deg a frame on average, 5.4 in its fast half). level_yaw keeps
// the level's picks inside 22-48 deg and replaces those outside.
TEST(SelectPoses, TheYawRuleReadsTheLateralPosesOffTheWidthsLaw) {
  for (const std::size_t n : {std::size_t{400}, std::size_t{50}}) {
    std::vector<double> yaw;
    const auto ms = width_turn(n, yaw);
    PoseParams yaw_rule;
    yaw_rule.lateral_rule = LateralRule::Yaw;
    const PoseSelection s = select_poses(ms, yaw_rule);
    ASSERT_TRUE(s.ok()) << s.message;
    ASSERT_EQ(s.yaw_deg.size(), n);
    const double step = n == 400 ? 0.7 : 2.7;  // half a frame's turn where the pick lies
    EXPECT_NEAR(yaw[s.index[0]], -35.0, step) << n << " frames";
    EXPECT_NEAR(yaw[s.index[2]], 35.0, step) << n << " frames";
    if (n == 400) {
      for (std::size_t i = 0; i < n; ++i) {
        if (std::abs(yaw[i]) < 80.0 && std::abs(yaw[i]) > 5.0) {
          EXPECT_NEAR(s.yaw_deg[i], std::abs(yaw[i]), 1.0) << "frame " << i;
        }
      }
    }
    PoseParams level;
    level.lateral_rule = LateralRule::Level;
    const PoseSelection l = select_poses(ms, level);
    ASSERT_TRUE(l.ok());
    EXPECT_TRUE(l.yaw_deg.empty());
  }
  // level_yaw (the default) keeps the level's picks at 36.1 deg, inside 22-48; with a level
  // of 0.95 they would lie at 14.4 deg, so it takes the yaw rule's instead.
  std::vector<double> y;
  const auto turn400 = width_turn(400, y);
  const PoseSelection kept = select_poses(turn400, PoseParams{});
  PoseParams level;
  level.lateral_rule = LateralRule::Level;
  EXPECT_EQ(kept.level_picks_kept, 2);
  EXPECT_EQ(kept.index, select_poses(turn400, level).index);
  PoseParams high;
  high.lateral_level = 0.95;
  level.lateral_level = 0.95;
  EXPECT_NEAR(y[select_poses(turn400, level).index[0]], -14.4, 1.5);
  const PoseSelection moved = select_poses(turn400, high);
  EXPECT_EQ(moved.level_picks_kept, 0);
  EXPECT_NEAR(y[moved.index[0]], -35.0, 0.7);
  EXPECT_NEAR(y[moved.index[2]], 35.0, 0.7);
  PoseParams bad;
  bad.lateral_yaw_deg = 95.0;
  std::vector<double> yaw;
  EXPECT_THROW(select_poses(width_turn(100, yaw), bad), std::invalid_argument);
}

// The same uneven turn with an offset on the depth slope (an arm held nearer on one side): Level's
// crossings lie at |yaw| 21.6 deg, at frames 101 and 197, and their midpoint is at 5.4 deg;
// the slope, 0.8 sin(yaw) + 0.3, is midway between its values there (0.3: the offset cancels) at
// yaw 0, frame 133. Smoothed with sigma 5 across the change of speed at that frame, the pick
// stays within a frame (0.68 deg) of it. A slope that is not monotonic between the crossings
// leaves Level's pick.
TEST(SelectPoses, LevelSlopeFindsTheFrontalPoseOfAnUnevenTurn) {
  std::vector<double> yaw;
  auto ms = width_turn(400, yaw);
  for (auto& m : ms) m.depth_slope_mm_per_px += 0.3;
  PoseParams p;
  p.frontal_rule = FrontalRule::LevelSlope;
  const PoseSelection s = select_poses(ms, p);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_NEAR(yaw[s.index[1]], 0.0, 0.7);
  ASSERT_EQ(s.frontal_slope.size(), ms.size());
  PoseParams level;
  level.frontal_rule = FrontalRule::Level;
  const std::size_t at_level = select_poses(ms, level).index[1];
  EXPECT_NEAR(yaw[at_level], 5.4, 1.0);
  // A bump that turns the slope back between the crossings (elbows pulled back do that).
  for (std::size_t i = 0; i < ms.size(); ++i)
    ms[i].depth_slope_mm_per_px += 0.4 * std::exp(-0.5 * std::pow((yaw[i] - 10.0) / 3.0, 2));
  EXPECT_EQ(select_poses(ms, p).index[1], at_level);
  // The lateral poses are Level's.
  EXPECT_EQ(s.index[0], select_poses(ms, level).index[0]);
  EXPECT_EQ(s.index[2], select_poses(ms, level).index[2]);
}

// A short uneven turn (70 frames, 2.6 deg a frame): the frontal level's crossings lie ~17 frames
// apart, inside a sigma-10 kernel's +-30 frames, so that smoothing pulls their midpoint towards
// the slow side. At the frontal rule's own sigma, 5, the pick is at 7.8 deg (frame 27); at the
// lateral poses' sigma, 10, at 9.8 deg (frame 28); unsmoothed crossings give 5.4 deg.
TEST(SelectPoses, TheFrontalLevelHasItsOwnNarrowerSmoothing) {
  std::vector<double> yaw;
  const auto ms = width_turn(70, yaw);
  PoseParams level;
  level.frontal_rule = FrontalRule::Level;
  level.frontal_sigma_max_deg = 0.0;  // the 5 frames themselves (the cap: the next test)
  const PoseSelection s = select_poses(ms, level);
  ASSERT_TRUE(s.ok()) << s.message;
  EXPECT_DOUBLE_EQ(s.sigma_frames, 10.0);
  EXPECT_DOUBLE_EQ(s.frontal_sigma_frames, 5.0);
  ASSERT_EQ(s.frontal_smoothed.size(), ms.size());
  EXPECT_NEAR(yaw[s.index[1]], 7.8, 1.3);  // within half a frame
  PoseParams wide = level;
  wide.frontal_sigma_frames = 50.0;  // at most the curve's own sigma
  const PoseSelection w = select_poses(ms, wide);
  EXPECT_DOUBLE_EQ(w.frontal_sigma_frames, 10.0);
  EXPECT_NEAR(yaw[w.index[1]], 9.8, 1.3);
  EXPECT_GT(w.index[1], s.index[1]);
  // The lateral poses do not depend on it.
  EXPECT_EQ(w.index[0], s.index[0]);
  EXPECT_EQ(w.index[2], s.index[2]);
  PoseParams bad;
  bad.frontal_sigma_frames = 0.0;
  EXPECT_THROW(select_poses(ms, bad), std::invalid_argument);
}

// A 45-frame uneven turn (6 deg a frame in its fast third, 3 in the rest): the frontal rule's
// 5 frames of smoothing span 15-30 deg of it, and the fast side's large slopes pull the midway
// frame off yaw 0. Capped at 8 deg of a 180 deg turn (2 frames here) the pick comes nearer;
// on a 400-frame turn the cap (17.8 frames) does not bind and nothing changes.
TEST(SelectPoses, TheFrontalSmoothingSpansAtMostItsDegreesOfTheTurn) {
  std::vector<double> yaw;
  const auto ms = width_turn(45, yaw);
  PoseParams frames_only;
  frames_only.frontal_sigma_max_deg = 0.0;
  const PoseSelection a = select_poses(ms, frames_only);
  const PoseSelection b = select_poses(ms, PoseParams{});
  ASSERT_TRUE(a.ok() && b.ok()) << a.message << b.message;
  EXPECT_DOUBLE_EQ(a.frontal_sigma_frames, 5.0);
  EXPECT_DOUBLE_EQ(b.frontal_sigma_frames, 8.0 * 45.0 / 180.0);
  // 6.2 deg uncapped, 3.1 deg capped: one frame of the slow side (3 deg) apart.
  EXPECT_GT(std::abs(yaw[a.index[1]]), 5.0);
  EXPECT_LT(std::abs(yaw[b.index[1]]), 4.0);
  std::vector<double> long_yaw;
  const auto long_turn = width_turn(400, long_yaw);
  const PoseSelection c = select_poses(long_turn, frames_only);
  const PoseSelection d = select_poses(long_turn, PoseParams{});
  EXPECT_DOUBLE_EQ(d.frontal_sigma_frames, 5.0);
  EXPECT_EQ(c.index, d.index);
  PoseParams bad;
  bad.frontal_sigma_max_deg = -1.0;
  EXPECT_THROW(select_poses(ms, bad), std::invalid_argument);
}

// The patient's region: her widest rows scaled by her depth, the slope of her depth across the
// image, and the rows where she meets a border; a cabinet at the border, nearer than the wall,
// is a region of its own and counts for none of it.
TEST(MeasureFrame, WidthSlopeAndBordersOfThePatientsRegion) {
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  for (int y = 100; y < 480; ++y) {
    for (int x = 200; x < 440; ++x)
      d.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(900 + (x - 320) / 2);
  }
  d(cv::Rect(600, 0, 40, 480)).setTo(1400);  // furniture at the right border
  const FrameMeasure m = measure_frame(d, PoseParams{});
  ASSERT_TRUE(m.person);
  EXPECT_EQ(m.person_rows, 380);
  // 240 px wide at a mean depth of 900 + (x - 320) / 2 (integer) over x in [200, 440): 899.75.
  EXPECT_NEAR(m.width_px_at_1m, 240.0 * 0.89975, 1e-9);
  EXPECT_NEAR(m.depth_slope_mm_per_px, 0.5, 0.01);
  EXPECT_EQ(m.left_border_rows, 0);
  EXPECT_EQ(m.right_border_rows, 0);
  d(cv::Rect(0, 300, 200, 30)).setTo(950);  // her hand reaches the left border
  const FrameMeasure h = measure_frame(d, PoseParams{});
  EXPECT_EQ(h.left_border_rows, 30);
  EXPECT_EQ(h.right_border_rows, 0);
}

TEST(MeasureFrame, TheWidthIsAQuantileOfTheRowsSoElbowsDoNotSetIt) {
  // 380 rows 240 px wide at 1 m, 70 of them (18 %) widened to 400 px by elbows pointing out or
  // back: the widest rows are the elbows', the median row is the body's.
  cv::Mat d(480, 640, CV_16UC1, cv::Scalar(2500));
  d(cv::Rect(200, 100, 240, 380)).setTo(1000);
  d(cv::Rect(120, 250, 400, 70)).setTo(1000);
  PoseParams p;
  p.width_percentile = 0.9;
  EXPECT_NEAR(measure_frame(d, p).width_px_at_1m, 400.0, 1e-9);
  p.width_percentile = 0.5;
  EXPECT_NEAR(measure_frame(d, p).width_px_at_1m, 240.0, 1e-9);
  p.width_percentile = 1.5;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

}  // namespace
}  // namespace tb::pose
