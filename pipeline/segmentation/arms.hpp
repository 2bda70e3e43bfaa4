#pragma once

// Arm removal (thesis §4.3.1.3): the torso's own side edges are found in the horizontal depth
// gradient (negative transitions on the image's left half, positive on the right), isolated by
// region growing from a seed found by searching outward from the torso centroid, and every pixel
// from an edge to the image border is removed; above the edge's top end a 45° oblique cut
// removes the rest of the arm and keeps a portion of the shoulder.

#include <opencv2/core.hpp>
#include <vector>

namespace tb::seg {

enum class Side { Left, Right };  // side of the image

struct EdgeParams {
  double min_jump_mm = 30.0;  // depth step across two pixels that marks an edge
  int dilate_px = 1;          // edge dilation before region growing (joins broken edges)
  int seed_search_rows = 20;  // rows above and below the centroid row searched for a seed
  // Frontal views: the arms are behind the torso's sides, so only transitions to farther depth
  // going outward are torso edges. Lateral views: the near arm covers the torso's side from in
  // front, so the first step of either sign going outward is the torso's edge.
  bool any_sign = false;
  double lateral_min_jump_mm = 15.0;  // the near arm lies on the torso: a smaller step
  // The lateral edge carried up through the band: at most this many columns per row. The gap's
  // edge below the band is short and often curved (a hand on the hip), so its fitted slope
  // throws the line across the torso; 0: a vertical line at the gap edge's mean column.
  double lateral_edge_max_slope = 0.0;

  void validate() const;
};

struct TorsoEdge {
  bool found = false;
  std::vector<int> x;  // per image row: the edge column, -1 where the edge has no pixel
  int top_row = -1;    // the edge's top end point (x[top_row])
  int bottom_row = -1;
  cv::Point seed{-1, -1};
  cv::Mat region;  // CV_8UC1: the grown edge region
};

// Edge pixels of one sign of the horizontal gradient (no data counts as far away), on the pixels
// of `mask`'s rows [row_lo, row_hi] and of the given half (split at column `split_x`).
cv::Mat edge_candidates(const cv::Mat& depth_mm, const cv::Mat& mask, Side side, int split_x,
                        int row_lo, int row_hi, const EdgeParams& params);

// Region growing (8-connected) in the binary `candidates` from `seed`.
cv::Mat grow_region(const cv::Mat& candidates, cv::Point seed);

// The first candidate pixel met going outward from (split_x, row) along the row, on rows
// row, row-1, row+1, ... up to `search_rows` away. (-1, -1) when there is none.
cv::Point find_seed(const cv::Mat& candidates, Side side, int split_x, int row, int search_rows);

// The whole step: candidates, seed, region, per-row edge (the innermost run of the region).
TorsoEdge find_torso_edge(const cv::Mat& depth_mm, const cv::Mat& mask, Side side, int split_x,
                          int centroid_row, int row_lo, int row_hi, const EdgeParams& params);

// The torso's edge where the hands-on-hips posture opens a gap between arm and torso, below the
// band [band_top, band_bottom]: the innermost real edge met going outward from `split_x` on the
// rows (band_bottom, band_bottom + band height] seeds the region growing, which follows the
// edge as far as it goes. `mask` is the whole foreground.
TorsoEdge find_gap_edge(const cv::Mat& depth_mm, const cv::Mat& mask, Side side, int split_x,
                        int band_top, int band_bottom, const EdgeParams& params);

// The torso's edge on the near arm's side of a lateral view. There the arm lies on the torso's
// side from in front, often with no depth step between them, so the edge is taken along the gap
// below the band (find_gap_edge) and a least-squares line through it, its slope bounded by
// `lateral_edge_max_slope`, is carried up through the band. (The thesis says only "find one edge of
// the torso, from the side of the closest arm"; this is how that edge is found when the arm covers
// it.)
TorsoEdge find_lateral_torso_edge(const cv::Mat& depth_mm, const cv::Mat& mask, Side side,
                                  int split_x, int band_top, int band_bottom,
                                  const EdgeParams& params);

// The edge of `upper` where it has one, else that of `lower` (rows in between are interpolated
// by remove_beyond_edge).
TorsoEdge merge_edges(const TorsoEdge& upper, const TorsoEdge& lower);

// Clears, on rows [row_lo, row_hi], every pixel from the edge to the image border on `side`.
// Rows the edge skips take the edge column of the nearest rows around them; rows below the edge
// take its last column when `extend_below` (an arm still beside the torso), else are kept.
void remove_beyond_edge(cv::Mat& mask, const TorsoEdge& edge, Side side, int row_lo, int row_hi,
                        bool extend_below);

// Clears, above the edge's top end (x0, y0), the pixels beyond the 45° line rising outward from it.
void oblique_cut(cv::Mat& mask, const TorsoEdge& edge, Side side);

}  // namespace tb::seg
