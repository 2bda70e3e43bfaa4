#include "pipeline/pose/foreground.hpp"

#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace tb::pose {

int otsu_threshold(const std::vector<double>& h) {
  double total = 0.0, sum = 0.0;
  int occupied = 0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    total += h[i];
    sum += static_cast<double>(i) * h[i];
    occupied += h[i] > 0.0;
  }
  if (occupied < 2) return -1;
  double w0 = 0.0, sum0 = 0.0, best = -1.0;
  int best_t = -1;
  for (std::size_t t = 0; t + 1 < h.size(); ++t) {
    w0 += h[t];
    sum0 += static_cast<double>(t) * h[t];
    const double w1 = total - w0;
    if (w0 <= 0.0 || w1 <= 0.0) continue;
    const double m0 = sum0 / w0, m1 = (sum - sum0) / w1;
    const double between = w0 * w1 * (m0 - m1) * (m0 - m1);
    if (between > best) {
      best = between;
      best_t = static_cast<int>(t);
    }
  }
  return best_t;
}

int otsu_threshold_u8(const cv::Mat& image) {
  CV_Assert(image.type() == CV_8UC1);
  std::vector<double> h(256, 0.0);
  for (int y = 0; y < image.rows; ++y) {
    const auto* row = image.ptr<std::uint8_t>(y);
    for (int x = 0; x < image.cols; ++x) h[row[x]] += 1.0;
  }
  return otsu_threshold(h);
}

void ForegroundParams::validate() const {
  if (histogram_bins < 2 || histogram_bins > 65536)
    throw std::invalid_argument("foreground.histogram_bins must be in [2, 65536]");
  if (!(min_separation_mm >= 0.0))
    throw std::invalid_argument("foreground.min_separation_mm must be >= 0");
  if (!(min_foreground_fraction >= 0.0 && min_foreground_fraction < 1.0)) {
    throw std::invalid_argument("foreground.min_foreground_fraction must be in [0, 1)");
  }
}

std::vector<double> depth_histogram_mm(const cv::Mat& depth) {
  CV_Assert(depth.type() == CV_16UC1);
  std::vector<std::uint32_t> counts(65536, 0);
  for (int y = 0; y < depth.rows; ++y) {
    const auto* row = depth.ptr<std::uint16_t>(y);
    for (int x = 0; x < depth.cols; ++x) ++counts[row[x]];
  }
  counts[0] = 0;
  std::size_t top = counts.size();
  while (top > 1 && counts[top - 1] == 0) --top;
  return std::vector<double>(counts.begin(), counts.begin() + static_cast<std::ptrdiff_t>(top));
}

DepthSplit otsu_depth_split(const std::vector<double>& hist_mm, int bins) {
  DepthSplit s;
  int lo = -1, hi = -1;
  for (std::size_t d = 1; d < hist_mm.size(); ++d) {
    if (hist_mm[d] <= 0.0) continue;
    if (lo < 0) lo = static_cast<int>(d);
    hi = static_cast<int>(d);
    s.valid_px += static_cast<int>(hist_mm[d]);
  }
  if (lo < 0 || hi == lo) return s;
  s.lo_mm = lo;
  s.hi_mm = hi;
  const double scale = static_cast<double>(bins - 1) / (hi - lo);
  std::vector<double> h(static_cast<std::size_t>(bins), 0.0);
  for (int d = lo; d <= hi; ++d)
    h[static_cast<std::size_t>((d - lo) * scale + 0.5)] += hist_mm[static_cast<std::size_t>(d)];
  const int t = otsu_threshold(h);
  if (t < 0) return s;
  s.split = true;
  s.threshold_mm = lo + (t + 0.5) / scale;
  s.limit_mm = static_cast<int>(std::min(65535.0, s.threshold_mm));
  double n0 = 0, s0 = 0, n1 = 0, s1 = 0;
  for (int d = lo; d <= hi; ++d) {
    const double w = hist_mm[static_cast<std::size_t>(d)];
    if (d <= s.limit_mm) {
      n0 += w;
      s0 += w * d;
    } else {
      n1 += w;
      s1 += w * d;
    }
  }
  s.near_px = n0;
  s.separation_mm = (n0 > 0 && n1 > 0) ? s1 / n1 - s0 / n0 : 0.0;
  return s;
}

void depth_range_mask(const cv::Mat& depth, std::uint16_t limit, cv::Mat& mask) {
  CV_Assert(depth.type() == CV_16UC1);
  mask.create(depth.size(), CV_8UC1);
  for (int y = 0; y < depth.rows; ++y) {
    const auto* d = depth.ptr<std::uint16_t>(y);
    auto* m = mask.ptr<std::uint8_t>(y);
    for (int x = 0; x < depth.cols; ++x) m[x] = (d[x] != 0 && d[x] <= limit) ? 255 : 0;
  }
}

int central_component(const cv::Mat& labels, int n) {
  std::vector<int> count(static_cast<std::size_t>(std::max(n, 1)), 0);
  const int x0 = labels.cols / 3, x1 = labels.cols - labels.cols / 3;
  for (int y = 0; y < labels.rows; ++y) {
    const int* l = labels.ptr<int>(y);
    for (int x = x0; x < x1; ++x) ++count[static_cast<std::size_t>(l[x])];
  }
  int best = 0, best_count = 0;
  for (int i = 1; i < n; ++i) {
    if (count[static_cast<std::size_t>(i)] > best_count) {
      best_count = count[static_cast<std::size_t>(i)];
      best = i;
    }
  }
  return best;
}

Foreground depth_foreground(const cv::Mat& depth, const ForegroundParams& p) {
  CV_Assert(depth.type() == CV_16UC1);
  Foreground f;
  f.mask = cv::Mat::zeros(depth.size(), CV_8UC1);
  const DepthSplit split = otsu_depth_split(depth_histogram_mm(depth), p.histogram_bins);
  f.valid_px = split.valid_px;
  if (!split.split) return f;
  f.threshold_mm = split.threshold_mm;
  depth_range_mask(depth, static_cast<std::uint16_t>(split.limit_mm), f.mask);
  if (p.largest_component) {
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(f.mask, labels, stats, centroids, 8, CV_32S);
    int best = 0, best_area = 0;
    for (int i = 1; i < n; ++i) {
      if (stats.at<int>(i, cv::CC_STAT_AREA) > best_area) {
        best_area = stats.at<int>(i, cv::CC_STAT_AREA);
        best = i;
      }
    }
    if (p.central_component) {
      const int central = central_component(labels, n);
      if (central > 0) best = central;
    }
    f.mask = labels == best;
    if (best == 0) f.mask.setTo(0);
  }
  f.count = cv::countNonZero(f.mask);
  f.person = split.separation_mm >= p.min_separation_mm &&
             f.count >= p.min_foreground_fraction * static_cast<double>(depth.total());
  return f;
}

}  // namespace tb::pose
