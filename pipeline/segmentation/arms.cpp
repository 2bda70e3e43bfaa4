#include "pipeline/segmentation/arms.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <tuple>
#include <utility>

namespace tb::seg {

void EdgeParams::validate() const {
  if (!(min_jump_mm > 0.0)) throw std::invalid_argument("segmentation.min_jump_mm must be > 0");
  if (dilate_px < 0 || dilate_px > 10)
    throw std::invalid_argument("segmentation.dilate_px must be in [0, 10]");
  if (seed_search_rows < 0)
    throw std::invalid_argument("segmentation.seed_search_rows must be >= 0");
  if (!(lateral_min_jump_mm > 0.0))
    throw std::invalid_argument("segmentation.lateral_min_jump_mm must be > 0");
  if (!(lateral_edge_max_slope >= 0.0 && lateral_edge_max_slope <= 10.0))
    throw std::invalid_argument("segmentation.lateral_edge_max_slope must be in [0, 10]");
}

cv::Mat edge_candidates(const cv::Mat& depth, const cv::Mat& mask, Side side, int split_x,
                        int row_lo, int row_hi, const EdgeParams& p) {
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
        edge = std::abs(g) >= p.min_jump_mm &&
               (mask.at<std::uint8_t>(y, x + 1) || mask.at<std::uint8_t>(y, x - 1));
      }
      if (edge) out.at<std::uint8_t>(y, x) = 255;
    }
  }
  if (p.dilate_px > 0) {
    const cv::Mat k = cv::getStructuringElement(cv::MORPH_RECT,
                                                cv::Size(2 * p.dilate_px + 1, 2 * p.dilate_px + 1));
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

namespace {

int rows_spanned(const cv::Mat& region) {
  cv::Mat rows;
  cv::reduce(region, rows, 1, cv::REDUCE_MAX);
  return cv::countNonZero(rows);
}

// Grows from the candidates met going outward from split_x on each of `rows` (in order), and
// returns the first region spanning at least `min_rows` rows: a speckle hole inside the body
// makes a tiny candidate region and is passed over.
std::pair<cv::Point, cv::Mat> first_real_edge(const cv::Mat& c, Side side, int split_x,
                                              const std::vector<int>& rows, int min_rows) {
  cv::Mat rejected = cv::Mat::zeros(c.size(), CV_8UC1);
  for (const int y : rows) {
    if (y < 0 || y >= c.rows) continue;
    for (int k = 0; k < c.cols; ++k) {
      const int x =
          side == Side::Left ? std::min(split_x, c.cols - 1) - k : std::max(split_x, 0) + k;
      if (x < 0 || x >= c.cols) break;
      if (!c.at<std::uint8_t>(y, x) || rejected.at<std::uint8_t>(y, x)) continue;
      cv::Mat region = grow_region(c, {x, y});
      if (rows_spanned(region) >= min_rows) return {cv::Point(x, y), region};
      rejected |= region;
    }
  }
  return {cv::Point(-1, -1), cv::Mat()};
}

// Per row, the middle of the region's innermost run (scanning outward from split_x): the edge
// column; rows without region pixels get -1. Sets top_row / bottom_row.
void trace_innermost(TorsoEdge& e, Side side, int split_x) {
  const int rows = e.region.rows, cols = e.region.cols;
  e.x.assign(static_cast<std::size_t>(rows), -1);
  e.top_row = e.bottom_row = -1;
  for (int y = 0; y < rows; ++y) {
    const auto* r = e.region.ptr<std::uint8_t>(y);
    int first = -1, last = -1;
    for (int k = 0; k < cols; ++k) {
      const int x = side == Side::Left ? std::min(split_x, cols - 1) - k : std::max(split_x, 0) + k;
      if (x < 0 || x >= cols) break;
      if (r[x]) {
        if (first < 0) first = x;
        last = x;
      } else if (first >= 0) {
        break;
      }
    }
    if (first < 0) continue;
    e.x[static_cast<std::size_t>(y)] = (first + last) / 2;
    if (e.top_row < 0) e.top_row = y;
    e.bottom_row = y;
  }
}

}  // namespace

TorsoEdge find_torso_edge(const cv::Mat& depth, const cv::Mat& mask, Side side, int split_x,
                          int centroid_row, int row_lo, int row_hi, const EdgeParams& p) {
  p.validate();
  TorsoEdge e;
  e.x.assign(static_cast<std::size_t>(depth.rows), -1);
  const cv::Mat c = edge_candidates(depth, mask, side, split_x, row_lo, row_hi, p);
  std::vector<int> rows;
  for (int k = 0; k <= 2 * p.seed_search_rows; ++k)
    rows.push_back(centroid_row + ((k % 2) ? (k + 1) / 2 : -(k / 2)));
  const int min_rows =
      std::max(3, (std::min(row_hi, depth.rows - 1) - std::max(row_lo, 0) + 1) / 4);
  std::tie(e.seed, e.region) = first_real_edge(c, side, split_x, rows, min_rows);
  if (e.seed.x < 0) return e;
  trace_innermost(e, side, split_x);
  e.found = e.top_row >= 0;
  return e;
}

TorsoEdge find_gap_edge(const cv::Mat& depth, const cv::Mat& mask, Side side, int split_x,
                        int band_top, int band_bottom, const EdgeParams& p) {
  p.validate();
  TorsoEdge e;
  e.x.assign(static_cast<std::size_t>(depth.rows), -1);
  const int below_lo = band_bottom + 1;
  const int below_hi = std::min(depth.rows - 1, band_bottom + std::max(1, band_bottom - band_top));
  if (below_lo > below_hi) return e;
  const cv::Mat c = edge_candidates(depth, mask, side, split_x, below_lo, below_hi, p);
  // The innermost real edge met going outward on the rows below the band: the gap's torso side.
  // Rows are tried in the order of their first candidate's distance from the split.
  std::vector<std::pair<int, int>> order;  // (distance, row)
  for (int y = below_lo; y <= below_hi; ++y) {
    const cv::Point q = find_seed(c, side, split_x, y, 0);
    if (q.x >= 0) order.emplace_back(std::abs(q.x - split_x), y);
  }
  std::sort(order.begin(), order.end());
  std::vector<int> rows;
  for (const auto& o : order) rows.push_back(o.second);
  std::tie(e.seed, e.region) =
      first_real_edge(c, side, split_x, rows, std::max(3, (below_hi - below_lo + 1) / 4));
  if (e.seed.x < 0) return e;
  trace_innermost(e, side, split_x);
  e.found = e.top_row >= 0;
  return e;
}

TorsoEdge find_lateral_torso_edge(const cv::Mat& depth, const cv::Mat& mask, Side side, int split_x,
                                  int band_top, int band_bottom, const EdgeParams& p) {
  TorsoEdge e = find_gap_edge(depth, mask, side, split_x, band_top, band_bottom, p);
  if (!e.found) return e;
  // A least-squares line x = a + b y through the gap's edge, its slope bounded, carried up
  // through the band.
  double n = 0, sy = 0, sx = 0, syy = 0, sxy = 0;
  for (int y = e.top_row; y <= e.bottom_row; ++y) {
    const int x = e.x[static_cast<std::size_t>(y)];
    if (x < 0) continue;
    n += 1;
    sy += y;
    sx += x;
    syy += static_cast<double>(y) * y;
    sxy += static_cast<double>(x) * y;
  }
  e.x.assign(static_cast<std::size_t>(depth.rows), -1);
  e.found = false;
  if (n < 2) return e;
  const double den = n * syy - sy * sy;
  const double b = std::clamp(den != 0.0 ? (n * sxy - sx * sy) / den : 0.0,
                              -p.lateral_edge_max_slope, p.lateral_edge_max_slope);
  const double a = (sx - b * sy) / n;
  for (int y = std::max(0, band_top); y <= std::min(depth.rows - 1, band_bottom); ++y) {
    e.x[static_cast<std::size_t>(y)] =
        std::clamp(static_cast<int>(std::lround(a + b * y)), 0, depth.cols - 1);
  }
  e.top_row = std::max(0, band_top);
  e.bottom_row = std::min(depth.rows - 1, band_bottom);
  e.found = e.bottom_row >= e.top_row;
  return e;
}

TorsoEdge merge_edges(const TorsoEdge& upper, const TorsoEdge& lower) {
  if (!upper.found) return lower;
  if (!lower.found) return upper;
  TorsoEdge e = upper;
  for (std::size_t y = 0; y < e.x.size(); ++y) {
    if (e.x[y] < 0 && y < lower.x.size()) e.x[y] = lower.x[y];
  }
  e.top_row = std::min(upper.top_row, lower.top_row);
  e.bottom_row = std::max(upper.bottom_row, lower.bottom_row);
  e.region = upper.region | lower.region;
  return e;
}

void remove_beyond_edge(cv::Mat& mask, const TorsoEdge& e, Side side, int row_lo, int row_hi,
                        bool extend_below) {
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
      x = static_cast<int>(
          e.x[static_cast<std::size_t>(a)] +
          t * (e.x[static_cast<std::size_t>(b)] - e.x[static_cast<std::size_t>(a)]));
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
