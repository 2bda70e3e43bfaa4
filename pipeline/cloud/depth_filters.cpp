#include "pipeline/cloud/depth_filters.hpp"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

namespace tb::cloud {

void BilateralParams::validate() const {
  if (half_window_px < 1 || half_window_px > 50)
    throw std::invalid_argument("bilateral.half_window_px must be in [1, 50]");
  if (!(spatial_sigma_px > 0.0))
    throw std::invalid_argument("bilateral.spatial_sigma_px must be > 0");
  if (!(range_sigma_fraction > 0.0) && !(range_sigma_mm > 0.0)) {
    throw std::invalid_argument("bilateral: range_sigma_fraction or range_sigma_mm must be > 0");
  }
}

void ClosingParams::validate() const {
  if (disk_radius_px < 1 || disk_radius_px > 50)
    throw std::invalid_argument("closing.disk_radius_px must be in [1, 50]");
}

cv::Mat bilateral_filter_depth(const cv::Mat& depth, const BilateralParams& p) {
  p.validate();
  CV_Assert(depth.type() == CV_16UC1);
  double lo = 0, hi = 0;
  cv::minMaxLoc(depth, &lo, &hi, nullptr, nullptr, depth > 0);
  const double sigma_r =
      p.range_sigma_mm > 0.0 ? p.range_sigma_mm : std::max(1.0, p.range_sigma_fraction * (hi - lo));
  const int w = p.half_window_px;
  std::vector<double> spatial(static_cast<std::size_t>((2 * w + 1) * (2 * w + 1)));
  for (int dy = -w; dy <= w; ++dy) {
    for (int dx = -w; dx <= w; ++dx) {
      spatial[static_cast<std::size_t>((dy + w) * (2 * w + 1) + dx + w)] =
          std::exp(-(dx * dx + dy * dy) / (2.0 * p.spatial_sigma_px * p.spatial_sigma_px));
    }
  }
  const double inv_2r2 = 1.0 / (2.0 * sigma_r * sigma_r);
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_16UC1);
#pragma omp parallel for schedule(dynamic, 8)
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      const double c = depth.at<std::uint16_t>(y, x);
      if (c <= 0.0) continue;
      double sw = 0.0, sv = 0.0;
      for (int dy = -w; dy <= w; ++dy) {
        const int yy = y + dy;
        if (yy < 0 || yy >= depth.rows) continue;
        const auto* row = depth.ptr<std::uint16_t>(yy);
        for (int dx = -w; dx <= w; ++dx) {
          const int xx = x + dx;
          if (xx < 0 || xx >= depth.cols || row[xx] == 0) continue;
          const double d = row[xx] - c;
          const double wgt = spatial[static_cast<std::size_t>((dy + w) * (2 * w + 1) + dx + w)] *
                             std::exp(-d * d * inv_2r2);
          sw += wgt;
          sv += wgt * row[xx];
        }
      }
      out.at<std::uint16_t>(y, x) = static_cast<std::uint16_t>(std::lround(sv / sw));
    }
  }
  return out;
}

cv::Mat close_depth_holes(const cv::Mat& depth, const cv::Mat& keep, const ClosingParams& p) {
  p.validate();
  CV_Assert(depth.type() == CV_16UC1 && keep.type() == CV_8UC1 && keep.size() == depth.size());
  const cv::Mat valid = depth > 0;
  const int r = p.disk_radius_px;
  const cv::Mat disk = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * r + 1, 2 * r + 1));
  cv::Mat closed;
  cv::morphologyEx(valid, closed, cv::MORPH_CLOSE, disk);
  const cv::Mat added = closed & ~valid & (keep != 0);
  cv::Mat out = depth.clone();
  out.setTo(0, keep == 0);
  // The mean of the valid neighbours within the disk, for every added pixel.
  cv::Mat depth32, valid32, sum, count;
  depth.convertTo(depth32, CV_32F);
  depth32.setTo(0, ~valid);
  valid.convertTo(valid32, CV_32F, 1.0 / 255.0);
  cv::Mat kernel;
  disk.convertTo(kernel, CV_32F);
  cv::filter2D(depth32, sum, CV_32F, kernel, {-1, -1}, 0, cv::BORDER_CONSTANT);
  cv::filter2D(valid32, count, CV_32F, kernel, {-1, -1}, 0, cv::BORDER_CONSTANT);
  for (int y = 0; y < depth.rows; ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      if (!added.at<std::uint8_t>(y, x)) continue;
      const float n = count.at<float>(y, x);
      if (n > 0.5f)
        out.at<std::uint16_t>(y, x) =
            static_cast<std::uint16_t>(std::lround(sum.at<float>(y, x) / n));
    }
  }
  return out;
}

}  // namespace tb::cloud
