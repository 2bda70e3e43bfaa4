#include "pipeline/segmentation/arms.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

namespace tb::seg {

void EdgeParams::validate() const {
  if (!(min_jump_mm > 0.0)) throw std::invalid_argument("segmentation.min_jump_mm must be > 0");
  if (dilate_px < 0 || dilate_px > 10) throw std::invalid_argument("segmentation.dilate_px must be in [0, 10]");
  if (seed_search_rows < 0) throw std::invalid_argument("segmentation.seed_search_rows must be >= 0");
}

cv::Mat edge_candidates(const cv::Mat& depth, const cv::Mat& mask, Side side, int split_x, int row_lo, int row_hi,
                        const EdgeParams& p) {
  CV_Assert(depth.type() == CV_16UC1 && mask.type() == CV_8UC1 && depth.size() == mask.size());
  constexpr double kFar = 10000.0;  // no data: as far as a wall can be
  cv::Mat out = cv::Mat::zeros(depth.size(), CV_8UC1);
  auto d = [&](int y, int x) {
    const double v = depth.at<std::uint16_t>(y, x);
    return v > 0.0 ? v : kFar;
  };
  for (int y = std::max(0, row_lo); y <= std::min(depth.rows - 1, row_hi); ++y) {
    const int x0 = side == Side::Left ? 1 : std::max(1, split_x);
    const int x1 = side == Side::Left ? std::min(depth.cols - 2, split_x) : depth.cols - 2;
    for (int x = x0; x <= x1; ++x) {
      const double g = d(y, x + 1) - d(y, x - 1);
      // Left half: far to near going right (g < 0), the near pixel on the mask; right half: mirror.
      bool edge = side == Side::Left ? (g <= -p.min_jump_mm && mask.at<std::uint8_t>(y, x + 1))
                                     : (g >= p.min_jump_mm && mask.at<std::uint8_t>(y, x - 1));
      if (p.any_sign && !edge) {
        edge = std::abs(g) >= p.min_jump_mm && (mask.at<std::uint8_t>(y, x + 1) || mask.at<std::uint8_t>(y, x - 1));
      }
      if (edge) out.at<std::uint8_t>(y, x) = 255;
    }
  }
  if (p.dilate_px > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * p.dilate_px + 1, 2 * p.dilate_px + 1));
    cv::dilate(out, out, k);
  }
  return out;
}

cv::Mat grow_region(const cv::Mat& candidates, cv::Point seed) {
  CV_Assert(candidates.type() == CV_8UC1);
  cv::Mat region = cv::Mat::zeros(candidates.size(), CV_8UC1);
  if (seed.x < 0 || seed.y < 0 || seed.x >= candidates.cols || seed.y >= candidates.rows ||
      !candidates.at<std::uint8_t>(seed)) {
    return region;
  }
  std::vector<cv::Point> stack{seed};
  region.at<std::uint8_t>(seed) = 255;
  while (!stack.empty()) {
    const cv::Point q = stack.back();
    stack.pop_back();
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Point n(q.x + dx, q.y + dy);
        if (n.x < 0 || n.y < 0 || n.x >= candidates.cols || n.y >= candidates.rows) continue;
        if (!candidates.at<std::uint8_t>(n) || region.at<std::uint8_t>(n)) continue;
        region.at<std::uint8_t>(n) = 255;
        stack.push_back(n);
      }
    }
  }
  return region;
}

cv::Point find_seed(const cv::Mat& c, Side side, int split_x, int row, int search_rows) {
  for (int k = 0; k <= 2 * search_rows; ++k) {
    const int y = row + ((k % 2) ? (k + 1) / 2 : -(k / 2));
    if (y < 0 || y >= c.rows) continue;
    if (side == Side::Left) {
      for (int x = std::min(split_x, c.cols - 1); x >= 0; --x) {
        if (c.at<std::uint8_t>(y, x)) return {x, y};
      }
    } else {
      for (int x = std::max(split_x, 0); x < c.cols; ++x) {
        if (c.at<std::uint8_t>(y, x)) return {x, y};
      }
    }
  }
  return {-1, -1};
}

TorsoEdge find_torso_edge(const cv::Mat& depth, const cv::Mat& mask, Side side, int split_x, int centroid_row,
                          int row_lo, int row_hi, const EdgeParams& p) {
  p.validate();
  TorsoEdge e;
  e.x.assign(static_cast<std::size_t>(depth.rows), -1);
  const cv::Mat c = edge_candidates(depth, mask, side, split_x, row_lo, row_hi, p);
  e.seed = find_seed(c, side, split_x, centroid_row, p.seed_search_rows);
  if (e.seed.x < 0) return e;
  e.region = grow_region(c, e.seed);
  for (int y = 0; y < depth.rows; ++y) {
    // The innermost run of the region on this row: scan outward from the split.
    const auto* r = e.region.ptr<std::uint8_t>(y);
    int first = -1, last = -1;
    if (side == Side::Left) {
      for (int x = std::min(split_x, depth.cols - 1); x >= 0; --x) {
        if (r[x]) {
          if (first < 0) first = x;
          last = x;
        } else if (first >= 0) {
          break;
        }
      }
    } else {
      for (int x = std::max(split_x, 0); x < depth.cols; ++x) {
        if (r[x]) {
          if (first < 0) first = x;
          last = x;
        } else if (first >= 0) {
          break;
        }
      }
    }
    if (first < 0) continue;
    e.x[static_cast<std::size_t>(y)] = (first + last) / 2;
    if (e.top_row < 0) e.top_row = y;
    e.bottom_row = y;
  }
  e.found = e.top_row >= 0;
  return e;
}

void remove_beyond_edge(cv::Mat& mask, const TorsoEdge& e, Side side, int row_lo, int row_hi, bool extend_below) {
  if (!e.found) return;
  const int n = mask.rows;
  for (int y = std::max(0, row_lo); y <= std::min(n - 1, row_hi); ++y) {
    int x = e.x[static_cast<std::size_t>(y)];
    if (x < 0 && y > e.top_row && y < e.bottom_row) {
      // A gap in the edge: the nearest rows above and below, linearly.
      int a = y, b = y;
      while (e.x[static_cast<std::size_t>(a)] < 0) --a;
      while (e.x[static_cast<std::size_t>(b)] < 0) ++b;
      const double t = static_cast<double>(y - a) / (b - a);
      x = static_cast<int>(e.x[static_cast<std::size_t>(a)] + t * (e.x[static_cast<std::size_t>(b)] - e.x[static_cast<std::size_t>(a)]));
    }
    if (x < 0 && y > e.bottom_row && extend_below) x = e.x[static_cast<std::size_t>(e.bottom_row)];
    if (x < 0) continue;
    auto* m = mask.ptr<std::uint8_t>(y);
    if (side == Side::Left) {
      std::fill(m, m + std::min(x + 1, mask.cols), std::uint8_t{0});
    } else {
      std::fill(m + std::max(x, 0), m + mask.cols, std::uint8_t{0});
    }
  }
}

void oblique_cut(cv::Mat& mask, const TorsoEdge& e, Side side) {
  if (!e.found) return;
  const int x0 = e.x[static_cast<std::size_t>(e.top_row)], y0 = e.top_row;
  for (int y = 0; y < y0; ++y) {
    auto* m = mask.ptr<std::uint8_t>(y);
    if (side == Side::Left) {
      const int limit = x0 - (y0 - y);  // the line rises outward at 45°
      if (limit >= 0) std::fill(m, m + std::min(limit + 1, mask.cols), std::uint8_t{0});
    } else {
      const int limit = x0 + (y0 - y);
      if (limit < mask.cols) std::fill(m + std::max(limit, 0), m + mask.cols, std::uint8_t{0});
    }
  }
}

}  // namespace tb::seg
