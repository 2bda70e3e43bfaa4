#pragma once

// Background removal on a depth map (thesis §4.2.1): Otsu's threshold on the valid depths
// separates the patient from the wall behind her.

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

namespace tb::pose {

// Otsu's method on a histogram: the bin index t that maximises the between-class variance of
// the classes [0, t] and (t, n). Returns -1 when the histogram has fewer than two occupied bins.
int otsu_threshold(const std::vector<double>& histogram);

// Otsu on an 8-bit image (256 bins): pixels <= the returned value form the lower class.
int otsu_threshold_u8(const cv::Mat& image);

struct ForegroundParams {
  int histogram_bins = 256;          // as on a normalised 8-bit depth image (MATLAB graythresh)
  double min_separation_mm = 250.0;  // class means closer than this: no person before the wall
  double min_foreground_fraction = 0.01;  // fewer foreground pixels than this share: no person
  bool largest_component = true;  // keep one 8-connected region (drops floor specks), the one
                                  // `central_component` names
  // Which region is the patient: the one with most pixels in the middle third of the image's
  // columns (the camera faces her turning axis; furniture beside her is a region of its own),
  // or, when false, the largest (the thesis's rule; a cabinet can be larger than she is).
  bool central_component = true;

  void validate() const;
};

struct Foreground {
  cv::Mat mask;             // CV_8UC1 0/255: valid depth nearer than the threshold
  double threshold_mm = 0;  // Otsu's threshold
  int valid_px = 0;         // pixels with depth data
  int count = 0;            // foreground pixels
  bool person = false;      // a foreground that passes the checks above
};

// Histogram of a CV_16UC1 depth map in 1 mm bins (index = depth in mm; bin 0, no data, is 0).
std::vector<double> depth_histogram_mm(const cv::Mat& depth_mm);

// Otsu's split of the valid depths, from their 1 mm histogram: the depths are binned into
// `histogram_bins` between their minimum and maximum (as on a normalised depth image).
struct DepthSplit {
  int valid_px = 0;
  int lo_mm = 0, hi_mm = 0;    // valid depth range
  int limit_mm = 0;            // foreground: 0 < depth <= limit_mm
  double threshold_mm = 0.0;   // Otsu's threshold (the upper edge of the last near bin)
  double separation_mm = 0.0;  // mean far depth - mean near depth
  double near_px = 0.0;        // pixels at or below the limit
  bool split = false;          // a threshold exists (two occupied bins at least)
};
DepthSplit otsu_depth_split(const std::vector<double>& histogram_mm, int bins);

// Foreground of a CV_16UC1 depth map (mm, 0 = no data).
Foreground depth_foreground(const cv::Mat& depth_mm, const ForegroundParams& params);

// CV_8UC1 0/255: the pixels with depth data at most `limit_mm`, into `mask` (reallocated only
// when its size or type differs).
void depth_range_mask(const cv::Mat& depth_mm, std::uint16_t limit_mm, cv::Mat& mask);

// The label of the region of `labels` (connectedComponents' output, `n` labels, 0 = none) with
// most pixels in the middle third of the columns; 0 when no region reaches it.
int central_component(const cv::Mat& labels, int n);

}  // namespace tb::pose
