#include "pipeline/segmentation/torso_limits.hpp"

#include <algorithm>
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
}

BottomLimit bottom_limit(const cv::Mat& depth, const cv::Mat& fg, int top,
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
  const int y_end = depth.rows / 2;
  for (int y = std::max(r, std::max(0, top)); y < std::min(y_end, depth.rows - r); ++y) {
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
  if (*it > 0) out.row = static_cast<int>(it - out.projection.begin());
  return out;
}

}  // namespace tb::seg
