#pragma once

// Preliminary processing of a segmented depth map (thesis §4.4.1): the bilateral filter
// (Tomasi & Manduchi 1998) and a closing with a disk of radius 5 that fills small holes. Both
// work on CV_16UC1 depth (mm, 0 = no data) inside a segmentation mask.

#include <opencv2/core.hpp>

namespace tb::cloud {

struct BilateralParams {
  // The thesis ran the MATLAB bilateral-filter script of the MathWorks exchange (bfilter2), whose
  // defaults are a half window of 5 px, a spatial sigma of 3 px and a range sigma of 0.1 of the
  // normalised image's range; those are the defaults here, the range sigma taken as that share
  // of the map's valid depth span (about 30 mm on a segmented torso), or fixed in mm when > 0.
  int half_window_px = 5;
  double spatial_sigma_px = 3.0;
  double range_sigma_fraction = 0.1;
  double range_sigma_mm = 0.0;  // > 0: use this instead of the fraction

  void validate() const;  // throws std::invalid_argument naming the parameter
};

// Bilateral filter over the valid pixels: pixels without data are never used as neighbours and
// stay without data (no spreading, no averaging in of zeros).
cv::Mat bilateral_filter_depth(const cv::Mat& depth_mm, const BilateralParams& params);

struct ClosingParams {
  int disk_radius_px = 5;  // thesis §4.4.1

  void validate() const;
};

// Morphological closing of the valid-depth mask with a disk; the pixels it adds inside `keep`
// (the segmentation mask) get the mean depth of the valid pixels within the disk around them.
// Pixels outside `keep` are never added: what the segmentation removed stays removed.
cv::Mat close_depth_holes(const cv::Mat& depth_mm, const cv::Mat& keep,
                          const ClosingParams& params);

}  // namespace tb::cloud
