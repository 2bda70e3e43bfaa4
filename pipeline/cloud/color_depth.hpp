#pragma once

// Color aligned to depth (thesis §4.4.1: "using the depth map as the reference, [color] is
// aligned such that each color pixel corresponds to the same point in the real world") and the
// GrabCut refinement of the depth mask on that aligned color (Rother et al. 2004, OpenCV).

#include <opencv2/core.hpp>

#include "pipeline/io/calibration.hpp"

namespace tb::cloud {

// For every valid depth pixel, the color of the point it sees (depth pixel -> 3D -> color camera,
// bilinear sampling); CV_8UC3 at the depth map's size, black where no color is found.
// `valid_color` (optional) marks the depth pixels that received a color.
cv::Mat align_color_to_depth(const cv::Mat& depth_mm, const cv::Mat& color_bgr,
                             const io::Calibration& calibration, cv::Mat* valid_color = nullptr);

struct GrabCutParams {
  int iterations = 5;  // OpenCV's grabCut iterations
  int sure_margin_px =
      10;  // mask eroded by this much: sure foreground; dilated: beyond is sure background

  void validate() const;
};

// GrabCut on the aligned color, initialised from the depth mask: the mask eroded by the margin is
// sure foreground, the band around its border probable foreground / background, and everything
// farther than the margin outside it sure background. Returns the foreground mask (CV_8UC1 0/255),
// never larger than the dilated input mask.
cv::Mat grabcut_refine(const cv::Mat& aligned_bgr, const cv::Mat& depth_mask,
                       const GrabCutParams& params);

}  // namespace tb::cloud
