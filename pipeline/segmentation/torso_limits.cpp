#include "pipeline/segmentation/torso_limits.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tb::seg {

std::vector<int> row_projection(const cv::Mat& mask) {
  CV_Assert(mask.type() == CV_8UC1);
  std::vector<int> p(static_cast<std::size_t>(mask.rows), 0);
  for (int y = 0; y < mask.rows; ++y)
    p[static_cast<std::size_t>(y)] = cv::countNonZero(mask.row(y));
  return p;
}

int top_limit(const cv::Mat& mask) {
  const std::vector<int> p = row_projection(mask);
  const int peak = p.empty() ? 0 : *std::max_element(p.begin(), p.end());
  if (peak == 0) return -1;
  for (std::size_t y = 0; y < p.size(); ++y) {
    if (2 * p[y] >= peak) return static_cast<int>(y);
  }
  return -1;
}

void BottomLimitParams::validate() const {
  if (gradient_size < 3 || gradient_size % 2 == 0 || gradient_size > 201) {
    throw std::invalid_argument("segmentation.gradient_size must be odd and in [3, 201]");
  }
  if (!(min_slope_mm_per_px > 0.0 && max_slope_mm_per_px > min_slope_mm_per_px)) {
    throw std::invalid_argument(
        "segmentation slope band must satisfy 0 < min_slope_mm_per_px < max_slope_mm_per_px");
  }
  if (!(search_below_top_mm >= 0.0 && search_below_top_mm <= 5000.0)) {
    throw std::invalid_argument(
        "segmentation.search_below_top_mm must be in [0, 5000] (0: the image's top half)");
  }
  if (!(fold_band_fraction >= 0.0 && fold_band_fraction <= 1.0)) {
    throw std::invalid_argument(
        "segmentation.fold_band_fraction must be in [0, 1] (0: the maximum)");
  }
  if (!(fallback_below_top_mm >= 0.0 && fallback_below_top_mm <= 5000.0)) {
    throw std::invalid_argument(
        "segmentation.fallback_below_top_mm must be in [0, 5000] (0: no fallback)");
  }
}

std::pair<int, int> search_window(int rows, int top, double mean_depth_mm, double focal_px,
                                  const BottomLimitParams& p) {
  const int first = std::max(0, top);
  if (p.search_below_top_mm <= 0.0) return {first, rows / 2};
  if (!(focal_px > 0.0) || !(mean_depth_mm > 0.0)) {
    throw std::invalid_argument("bottom limit: the depth focal length and depth must be > 0");
  }
  const double px = p.search_below_top_mm * focal_px / mean_depth_mm;
  return {first, static_cast<int>(std::min<double>(rows, first + std::ceil(px)))};
}

BottomLimit bottom_limit(const cv::Mat& depth, const cv::Mat& fg, int top, double focal_px,
                         const BottomLimitParams& p) {
  p.validate();
  CV_Assert(depth.type() == CV_16UC1 && fg.type() == CV_8UC1 && depth.size() == fg.size());
  BottomLimit out;
  out.projection.assign(static_cast<std::size_t>(depth.rows), 0);
  out.slope = cv::Mat::zeros(depth.size(), CV_32F);
  double sum = 0.0;
  long n = 0;
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      if (fg.at<std::uint8_t>(y, x)) {
        sum += depth.at<std::uint16_t>(y, x);
        ++n;
      }
    }
  }
  if (n == 0) return out;
  const double mean = sum / static_cast<double>(n);
  const int r = p.gradient_size / 2;
  double kk = 0.0;
  for (int k = -r; k <= r; ++k) kk += k * k;
  const auto [y_begin, y_end] = search_window(depth.rows, top, mean, focal_px, p);
  for (int y = std::max(r, y_begin); y < std::min(y_end, depth.rows - r); ++y) {
    auto* s = out.slope.ptr<float>(y);
    int count = 0;
    for (int x = 0; x < depth.cols; ++x) {
      double acc = 0.0;
      bool ok = true;
      for (int k = -r; k <= r && ok; ++k) {
        const int yy = y + k;
        const double d = depth.at<std::uint16_t>(yy, x);
        ok = fg.at<std::uint8_t>(yy, x) && d < mean;
        acc += k * d;
      }
      if (!ok) continue;
      s[x] = static_cast<float>(acc / kk);
      count += s[x] >= p.min_slope_mm_per_px && s[x] < p.max_slope_mm_per_px;
    }
    out.projection[static_cast<std::size_t>(y)] = count;
  }
  const auto it = std::max_element(out.projection.begin(), out.projection.end());
  if (*it > 0) {
    out.row = static_cast<int>(it - out.projection.begin());
    if (p.fold_band_fraction > 0.0) {
      const double floor = p.fold_band_fraction * *it;
      const auto last = static_cast<int>(out.projection.size()) - 1;
      while (out.row < last && out.projection[static_cast<std::size_t>(out.row) + 1] >= floor)
        ++out.row;
    }
  } else if (p.fallback_below_top_mm > 0.0 && focal_px > 0.0 && top >= 0) {
    const int row = top + static_cast<int>(std::lround(p.fallback_below_top_mm * focal_px / mean));
    if (row < depth.rows) {
      out.row = row;
      out.estimated = true;
    }
  }
  return out;
}

}  // namespace tb::seg
