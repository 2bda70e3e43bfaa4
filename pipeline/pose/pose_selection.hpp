#pragma once

// Automatic pose selection (thesis §4.2.1-4.2.3), from depth only: per frame, Otsu removes the
// background and k-means quantises the foreground depth into classes; the area of the closest
// class is large when the flat chest and abdomen face the camera and small when an arm is the
// nearest part. Along the sequence that area is smoothed (Gaussian, sigma 10 frames); the two
// frames where the smoothed curve crosses its mean are the lateral poses, the frontal pose is
// midway between them, and the silhouette centroids tell left from right.

#include <array>
#include <cstddef>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "pipeline/io/enum_names.hpp"
#include "pipeline/pose/foreground.hpp"

namespace tb::pose {

// Which lateral view is Left: thesis §4.2.3 takes the view whose silhouette centroid is nearer
// the right border of the image (Right; Left reverses it). DepthSlope reads it off the body:
// turned with her left side towards the camera, her left (the image's right side) is nearer, so
// the patient's depth falls from the image's left to its right in the Left view.
enum class LeftViewSide { Right, Left, DepthSlope };
inline constexpr io::EnumName<LeftViewSide> kLeftViewSideNames[] = {
    {LeftViewSide::Right, "right"},
    {LeftViewSide::Left, "left"},
    {LeftViewSide::DepthSlope, "depth_slope"}};
const char* to_string(LeftViewSide side);

// The per-frame curve the poses are read from. ClosestClass is the thesis's (§4.2.1-4.2.2): the
// area of the nearest k-means depth class, which is large when the chest faces the camera, with
// the lateral poses where the smoothed curve crosses its mean. It inverts when the arms hang
// beside the torso (the closest class is then the breasts alone at the frontal pose).
// SilhouetteWidth is the patient's width (her widest rows, scaled by her depth), which is
// largest facing the camera and smallest side-on whatever she does with her arms; its lateral
// poses are where the smoothed curve crosses a level between its extremes (`lateral_level`).
enum class PoseCriterion { ClosestClass, SilhouetteWidth };
inline constexpr io::EnumName<PoseCriterion> kPoseCriterionNames[] = {
    {PoseCriterion::ClosestClass, "closest_class"},
    {PoseCriterion::SilhouetteWidth, "silhouette_width"}};
const char* to_string(PoseCriterion criterion);

// The frontal pose: midway (in frames) between the two lateral ones, as the thesis; Level:
// midway between the first and last crossings of a higher level of the SilhouetteWidth curve
// (`frontal_level`), which lie nearer the frontal pose, so that an uneven turn moves their
// midpoint less (with the closest-class curve, Level is the midpoint); LevelSlope: Level's two
// crossings lie at about the same yaw either side (the width is symmetric in yaw), and her depth
// slope across the image grows with the yaw's sine, so the frame between them where the slope
// (smoothed with the frontal sigma) is midway between its values at the two crossings is where
// she faces the camera, however unevenly she turned in between; the slope's offset from her arms
// cancels. It applies when that slope is monotonic between the crossings (elbows pulled back
// make it turn), else Level's midpoint stands. Symmetry: the frame between the lateral ones,
// nearest their midpoint, where the patient's smoothed depth slope across the image changes sign
// (facing the camera, her depth is symmetric). Level, LevelSlope and Symmetry fall back to the
// midpoint when their curve has no such crossing.
enum class FrontalRule { Midpoint, Level, Symmetry, LevelSlope };
inline constexpr io::EnumName<FrontalRule> kFrontalRuleNames[] = {
    {FrontalRule::Midpoint, "midpoint"},
    {FrontalRule::Level, "level"},
    {FrontalRule::Symmetry, "symmetry"},
    {FrontalRule::LevelSlope, "level_slope"}};
const char* to_string(FrontalRule rule);

// The lateral poses: Level is the SilhouetteWidth curve's crossings of `lateral_level` (or the
// closest-class curve's of its mean, the thesis's); Yaw reads each frame's yaw off her width
// with an elliptic cross-section's law, w(yaw)^2 = W_F^2 cos^2(yaw) + W_S^2 sin^2(yaw), where
// W_F is her widest (facing the camera) and W_S her narrowest on that side (side-on), and takes
// on each side of the frontal pose, between it and that side's narrowest frame, the frame whose
// yaw is nearest `lateral_yaw_deg` (docs/stages.md). The intervals are defined by the yaw
// (|yaw| 20-50 deg), which the width's level is not: arms hanging beside the torso and short,
// fast turns move a level's crossing out of the interval. LevelYaw keeps Level's pick where its
// yaw estimate lies within [lateral_yaw_min_deg, lateral_yaw_max_deg] (the interval less a
// margin for the estimate's error) and takes Yaw's elsewhere: inside the interval a larger turn
// covers more of the torso's sides.
enum class LateralRule { Level, Yaw, LevelYaw };
inline constexpr io::EnumName<LateralRule> kLateralRuleNames[] = {
    {LateralRule::Level, "level"}, {LateralRule::Yaw, "yaw"}, {LateralRule::LevelYaw, "level_yaw"}};
const char* to_string(LateralRule rule);

struct PoseParams {
  ForegroundParams foreground = [] {
    ForegroundParams f;
    f.largest_component = false;  // speed: the closest class is measured on the whole foreground
    return f;
  }();
  // Number of k-means depth classes of the foreground. The thesis tuned it "experimentally", so
  // that the major body parts stay separate (its figure 4.6). With more classes the torso front
  // itself is split (the breasts become a class of their own) and the frontal plateau of the
  // curve gets a dip; 3 keeps chest, breasts and abdomen together (docs/tuning.md, "Choices the
  // code cites").
  int kmeans_classes = 3;
  double smoothing_sigma_frames = 10.0;  // thesis §4.2.2
  // A recording shorter than the smoothing's +-3 sigma kernel is smoothed with the largest
  // sigma that fits, (frames - 1) / 6, instead of failing (too_few_frames), down to
  // min_adapted_sigma_frames.
  bool adapt_sigma = true;
  double min_adapted_sigma_frames = 2.0;
  PoseCriterion criterion = PoseCriterion::SilhouetteWidth;
  // SilhouetteWidth: the lateral poses' level and the frontal rule's, as fractions of the
  // smoothed curve's range above its minimum (chosen on thesis7 and the dev preset: README,
  // "What tuning may look at").
  double lateral_level = 0.72;
  double frontal_level = 0.9;
  // Level: the width curve whose crossings of frontal_level give the frontal pose is smoothed
  // with this sigma (at most the curve's own): the lateral poses' sigma, 10, widens and shifts
  // the frontal plateau of a short or uneven turn (chosen on thesis7 and dev draws, README).
  double frontal_sigma_frames = 5.0;
  // ... and at most this many degrees of a 180 deg turn (sigma <= this x frames / 180, at least
  // half a frame; 0: off): on a 40-60-frame turn 5 frames are 15-20 deg, and the sequence's ends
  // pull the depth slope's midway frame out of the frontal interval (docs/tuning.md).
  double frontal_sigma_max_deg = 8.0;
  // LevelSlope: chosen on thesis7 and dev seeds 1-8 (README, "What tuning may look at").
  FrontalRule frontal_rule = FrontalRule::LevelSlope;
  // Yaw: the middle of the lateral interval, and the width's smoothing in degrees of a 180 deg
  // turn (sigma = yaw_sigma_deg * frames / 180, at least 1 frame). Chosen on thesis7, dev and
  // stress seed 1 (docs/tuning.md).
  LateralRule lateral_rule = LateralRule::LevelYaw;
  double lateral_yaw_deg = 35.0;
  double lateral_yaw_min_deg = 22.0, lateral_yaw_max_deg = 48.0;
  double yaw_sigma_deg = 3.0;
  LeftViewSide left_view_side = LeftViewSide::DepthSlope;
  // The out-of-frame check fails a frontal frame where the patient's region reaches the left or
  // right image border on more than this share of her rows (a hand or an elbow at the border
  // does not stop the segmentation; her torso there does).
  double out_of_frame_tolerance_pct = 10.0;
  // The patient's region is the foreground within this depth behind its median depth. A person,
  // elbows out, spans well under it; the floor the Otsu split keeps in a bottom corner (seen at
  // 2 m behind a patient at 1 m with a low camera) lies beyond it.
  double person_depth_span_mm = 600.0;
  // SilhouetteWidth: her width is this quantile of her region's row counts. Her widest rows
  // (0.9) are the elbows' when her hands are on her hips, which stay wide side-on when the
  // elbows point back; the median-like rows are her body's (chosen on thesis7 and dev).
  double width_percentile = 0.55;

  void validate() const;  // throws std::invalid_argument naming the parameter
  // Frames the smoothing needs (a full kernel of +-3 sigma).
  std::size_t min_frames() const;
  // The sigma used on `frames` frames: smoothing_sigma_frames when they are enough, else the
  // adapted one (adapt_sigma), else 0 (too few).
  double sigma_for(std::size_t frames) const;
};

struct FrameMeasure {
  bool has_depth = false;  // any valid pixel
  bool person = false;     // a foreground was found (ForegroundParams checks)
  int foreground_px = 0;
  int closest_area_px = 0;  // pixels of the closest k-means class
  double centroid_x = 0.0;  // silhouette centroid column
  // The patient's region (the foreground within person_depth_span_mm of its median depth, the
  // central connected region): its width, its depth slope and where it meets the borders.
  double width_px_at_1m = 0.0;  // her width (a quantile of the row counts: width_percentile), in
                                // pixels as at 1 m from the camera (proportional to millimetres)
  double depth_slope_mm_per_px = 0.0;  // least-squares slope of her depth along the image columns
  int person_rows = 0;                 // rows holding her region
  int left_border_rows = 0, right_border_rows = 0;  // rows where it reaches the left/right border
};

FrameMeasure measure_frame(const cv::Mat& depth_mm, const PoseParams& params);

// Gaussian smoothing of a sequence; the ends are padded by replicating the end values.
std::vector<double> gaussian_smooth(const std::vector<double>& values, double sigma);

enum class PoseStatus { Ok, AllInvalid, NoPerson, TooFewFrames, NoCrossing, OutOfFrame };
const char* to_string(PoseStatus status);

struct PoseSelection {
  PoseStatus status = PoseStatus::Ok;
  std::string message;                     // why, when status != Ok
  std::array<std::size_t, 3> index{};      // sequence positions, in io::kViews order (L, F, R)
  std::array<std::size_t, 2> crossings{};  // the two mean crossings, in sequence order
  std::vector<double> area;                // raw closest-region area per frame (px)
  std::vector<double> smoothed;            // after the Gaussian
  double mean = 0.0;                       // mean of the smoothed curve
  double level = 0.0;                      // the level whose crossings are the lateral poses
  double sigma_frames = 0.0;               // the smoothing used (adapted on short recordings)
  // The frontal Level rule's curve and its sigma (empty and 0 with another rule), and with
  // LevelSlope the depth slope smoothed with that sigma.
  std::vector<double> frontal_smoothed;
  std::vector<double> frontal_slope;
  double frontal_sigma_frames = 0.0;
  PoseCriterion criterion = PoseCriterion::SilhouetteWidth;  // what `area` holds
  std::vector<double> slope;  // smoothed depth slope per frame (mm/px)
  // Yaw, LevelYaw: each frame's yaw estimate (deg, unsigned; empty with Level) and the
  // smoothing it used; LevelYaw: how many of Level's two picks it kept.
  std::vector<double> yaw_deg;
  double yaw_sigma_frames = 0.0;
  int level_picks_kept = 0;

  bool ok() const { return status == PoseStatus::Ok; }
};

// Selects the poses from the per-frame measures of a sequence (in time order).
PoseSelection select_poses(const std::vector<FrameMeasure>& measures, const PoseParams& params);

}  // namespace tb::pose
