#pragma once

// Torso limits on the frontal depth map (thesis §4.3.1.1-4.3.1.2): the top limit TL at the
// shoulders (Algorithm 1) and the bottom limit BL at the infra-mammary fold.

#include <opencv2/core.hpp>
#include <utility>
#include <vector>

namespace tb::seg {

// Foreground pixels per row (the horizontal projection).
std::vector<int> row_projection(const cv::Mat& mask);

// Algorithm 1: the first row whose foreground count reaches half of the projection's maximum.
// -1 for an empty mask.
int top_limit(const cv::Mat& mask);

struct BottomLimitParams {
  int gradient_size = 21;             // vertical gradient filter length (thesis: 21)
  double min_slope_mm_per_px = 1.0;   // binarisation: depth growing downwards at least this fast
  double max_slope_mm_per_px = 25.0;  // ... and slower than this (body-background edges)
  // The search window's length below TL, in millimetres at the foreground's mean depth: the fold
  // lies a body-sized distance below the shoulders wherever the camera puts them. 0: the thesis's
  // window, the image's top half.
  double search_below_top_mm = 350.0;
  // The projection's maximum lies on the lower pole's steepest rows, above the fold: BL moves
  // down to the last row of that band, the rows whose count stays >= this fraction of the
  // maximum. 0: the thesis's BL at the maximum.
  double fold_band_fraction = 0.3;
  // No slope pixel in the window (a flat chest: bilateral mastectomy, cup AA): BL this far below
  // TL, the fold's typical distance from the shoulders. 0: no fallback, the segmentation fails.
  double fallback_below_top_mm = 190.0;

  void validate() const;
};

struct BottomLimit {
  int row = -1;  // BL, or -1 when no row of the search range has a slope pixel (and no fallback)
  bool estimated = false;       // row placed by the fallback distance, not found
  std::vector<int> projection;  // slope pixels per row over the whole image (0 outside the search)
  cv::Mat slope;                // CV_32F vertical slope (mm/px), 0 where undefined
};

// The infra-mammary fold: depth kept where nearer than the foreground's mean depth (drops the
// arms, which are farther in a frontal view); vertical gradient over `gradient_size` rows (a
// least-squares slope, defined where all of them are kept); binarised to the band of slopes of
// a breast's lower pole; its horizontal projection over the search window (see
// `search_window`); BL at the maximum, moved down to the end of its band (fold_band_fraction).
BottomLimit bottom_limit(const cv::Mat& depth_mm, const cv::Mat& foreground, int top,
                         double focal_px, const BottomLimitParams& params);

// The rows [first, last) searched for BL: from `top` down `search_below_top_mm` at `mean_depth_mm`
// seen with the depth camera's vertical focal length `focal_px`, or the thesis's [top, rows / 2).
std::pair<int, int> search_window(int rows, int top, double mean_depth_mm, double focal_px,
                                  const BottomLimitParams& params);

}  // namespace tb::seg
