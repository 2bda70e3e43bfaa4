#pragma once

// Torso limits on the frontal depth map (thesis §4.3.1.1-4.3.1.2): the top limit TL at the
// shoulders (Algorithm 1) and the bottom limit BL at the infra-mammary fold.

#include <opencv2/core.hpp>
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

  void validate() const;
};

struct BottomLimit {
  int row = -1;                 // BL, or -1 when no row of the search range has a slope pixel
  std::vector<int> projection;  // slope pixels per row over the whole image (0 outside the search)
  cv::Mat slope;                // CV_32F vertical slope (mm/px), 0 where undefined
};

// The infra-mammary fold: depth kept where nearer than the foreground's mean depth (drops the
// arms, which are farther in a frontal view); vertical gradient over `gradient_size` rows (a
// least-squares slope, defined where all of them are kept); binarised to the band of slopes of
// a breast's lower pole; its horizontal projection over the rows [top, height/2) of the image
// (the chest lies in the top half); BL at the maximum.
BottomLimit bottom_limit(const cv::Mat& depth_mm, const cv::Mat& foreground, int top,
                         const BottomLimitParams& params);

}  // namespace tb::seg
