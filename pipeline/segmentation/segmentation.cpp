#include "pipeline/segmentation/segmentation.hpp"

#include <fmt/format.h>

#include <opencv2/imgproc.hpp>

namespace tb::seg {
namespace {

cv::Mat band(const cv::Mat& mask, int top, int bottom) {
  cv::Mat out = cv::Mat::zeros(mask.size(), CV_8UC1);
  const int a = std::max(0, top), b = std::min(mask.rows - 1, bottom);
  if (b >= a) mask.rowRange(a, b + 1).copyTo(out.rowRange(a, b + 1));
  return out;
}

cv::Point centroid_of(const cv::Mat& mask) {
  const cv::Moments m = cv::moments(mask, true);
  if (m.m00 <= 0.0) return {-1, -1};
  return {static_cast<int>(m.m10 / m.m00 + 0.5), static_cast<int>(m.m01 / m.m00 + 0.5)};
}

}  // namespace

void SegmentationParams::validate() const {
  foreground.validate();
  bottom.validate();
  edge.validate();
}

const char* to_string(SegStatus s) {
  switch (s) {
    case SegStatus::Ok:
      return "ok";
    case SegStatus::NoPerson:
      return "no_person";
    case SegStatus::NoTopLimit:
      return "no_top_limit";
    case SegStatus::NoBottomLimit:
      return "no_bottom_limit";
    case SegStatus::NoTorsoEdge:
      return "no_torso_edge";
  }
  return "unknown";
}

FrontalSegmentation segment_frontal(const cv::Mat& depth, double focal_px,
                                    const SegmentationParams& p) {
  p.validate();
  FrontalSegmentation s;
  auto fail = [&](SegStatus st, std::string msg) {
    s.status = st;
    s.message = std::move(msg);
    return s;
  };
  const pose::Foreground fg = pose::depth_foreground(depth, p.foreground);
  s.foreground = fg.mask;
  if (!fg.person)
    return fail(SegStatus::NoPerson, "no person in front of the background in the frontal frame");
  s.top = top_limit(fg.mask);
  if (s.top < 0) return fail(SegStatus::NoTopLimit, "no top limit: empty foreground");
  const BottomLimit bl = bottom_limit(depth, fg.mask, s.top, focal_px, p.bottom);
  s.bottom = bl.row;
  const std::string window = "between the top limit (row " + std::to_string(s.top) + ") and " +
                             (p.bottom.search_below_top_mm > 0.0
                                  ? fmt::format("{:g} mm below it", p.bottom.search_below_top_mm)
                                  : std::string("the middle of the image"));
  if (s.bottom <= s.top)
    return fail(SegStatus::NoBottomLimit, "no infra-mammary fold found " + window);
  if (bl.estimated) {
    s.message = fmt::format(
        "no infra-mammary fold found {}: BL placed {:g} mm below the top limit (row {})", window,
        p.bottom.fallback_below_top_mm, s.bottom);
  }
  const cv::Mat torso = band(fg.mask, s.top, s.bottom);
  s.centroid = centroid_of(torso);
  s.left_edge = find_torso_edge(depth, torso, Side::Left, s.centroid.x, s.centroid.y, s.top,
                                s.bottom, p.edge);
  s.right_edge = find_torso_edge(depth, torso, Side::Right, s.centroid.x, s.centroid.y, s.top,
                                 s.bottom, p.edge);
  if (!s.left_edge.found || !s.right_edge.found) {
    return fail(SegStatus::NoTorsoEdge, std::string("no torso edge on the ") +
                                            (!s.left_edge.found ? "left" : "right") +
                                            " of the frontal view");
  }
  s.rpc = torso.clone();
  remove_beyond_edge(s.rpc, s.left_edge, Side::Left, s.top, s.bottom, true);
  remove_beyond_edge(s.rpc, s.right_edge, Side::Right, s.top, s.bottom, true);
  // wPC_F: the whole view. Below the band the arms reach the hips: the torso's edges are
  // followed there along the gaps the hands-on-hips posture leaves (find_gap_edge) and joined to
  // the band's edges; rows below an edge's end keep their pixels (no arm there).
  const TorsoEdge wl =
      merge_edges(s.left_edge,
                  find_gap_edge(depth, fg.mask, Side::Left, s.centroid.x, s.top, s.bottom, p.edge));
  const TorsoEdge wr = merge_edges(
      s.right_edge,
      find_gap_edge(depth, fg.mask, Side::Right, s.centroid.x, s.top, s.bottom, p.edge));
  s.wpc = fg.mask.clone();
  remove_beyond_edge(s.wpc, wl, Side::Left, s.top, depth.rows - 1, false);
  remove_beyond_edge(s.wpc, wr, Side::Right, s.top, depth.rows - 1, false);
  if (p.oblique_cut) {
    oblique_cut(s.rpc, s.left_edge, Side::Left);
    oblique_cut(s.rpc, s.right_edge, Side::Right);
    oblique_cut(s.wpc, wl, Side::Left);
    oblique_cut(s.wpc, wr, Side::Right);
  }
  return s;
}

const char* to_string(SegmentationParams::ArmSide s) { return io::name_of(kArmSideNames, s); }

LateralSegmentation segment_lateral(const cv::Mat& depth, LateralView view, int top, int bottom,
                                    const SegmentationParams& p) {
  p.validate();
  LateralSegmentation s;
  auto fail = [&](SegStatus st, std::string msg) {
    s.status = st;
    s.message = std::move(msg);
    return s;
  };
  const pose::Foreground fg = pose::depth_foreground(depth, p.foreground);
  s.foreground = fg.mask;
  if (!fg.person)
    return fail(SegStatus::NoPerson, "no person in front of the background in the lateral frame");
  const cv::Mat torso = band(fg.mask, top, bottom);
  const cv::Point c = centroid_of(torso);
  if (c.x < 0) return fail(SegStatus::NoTopLimit, "no foreground between the frontal torso limits");
  // ArmSide::Nearer: the arm nearest the camera is on the side whose band pixels are nearer on
  // average, the side of the body turned towards the camera.
  double sum[2] = {0, 0};
  double n[2] = {0, 0};
  for (int y = std::max(0, top); y <= std::min(depth.rows - 1, bottom); ++y) {
    for (int x = 0; x < depth.cols; ++x) {
      if (!torso.at<std::uint8_t>(y, x)) continue;
      const int k = x < c.x ? 0 : 1;
      sum[k] += depth.at<std::uint16_t>(y, x);
      n[k] += 1;
    }
  }
  const double near_left = n[0] > 0 ? sum[0] / n[0] : 1e9,
               near_right = n[1] > 0 ? sum[1] / n[1] : 1e9;
  if (p.lateral_arm_side == SegmentationParams::ArmSide::View) {
    s.arm_side = view == LateralView::Right ? Side::Left : Side::Right;
  } else {
    s.arm_side = near_left <= near_right ? Side::Left : Side::Right;
  }
  EdgeParams edge = p.edge;
  edge.any_sign = true;
  edge.min_jump_mm = p.edge.lateral_min_jump_mm;
  s.edge = find_lateral_torso_edge(depth, fg.mask, s.arm_side, c.x, top, bottom, edge);
  if (!s.edge.found)
    return fail(SegStatus::NoTorsoEdge, "no torso edge on the near arm's side of the lateral view");
  s.rpc = torso.clone();
  remove_beyond_edge(s.rpc, s.edge, s.arm_side, top, bottom, true);
  if (p.lateral_oblique_cut) oblique_cut(s.rpc, s.edge, s.arm_side);
  return s;
}

}  // namespace tb::seg
