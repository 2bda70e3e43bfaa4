#pragma once

// A view's colored point cloud (thesis §4.4.2): the depth map back-projected through the depth
// camera's model, in millimetres in the depth camera's frame (x right, y down, z forward).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "pipeline/io/calibration.hpp"

namespace tb::cloud {

// The depth frame a cloud was back-projected from: its size and pinhole intrinsics (the lens
// distortion left out), for matching by projection into that frame (the core's projective
// association, docs/registration_core.md).
struct DepthGrid {
  int width = 0, height = 0;
  double fx = 0.0, fy = 0.0, cx = 0.0, cy = 0.0;
};

struct ViewCloud {
  std::vector<Eigen::Vector3f> points;           // mm
  std::vector<std::array<std::uint8_t, 3>> rgb;  // same length as points when colored, else empty
  std::vector<Eigen::Vector3f> normals;          // when computed (same length), else empty
  // Each point's pixel (y * width + x) in `grid`'s frame; empty once the cloud is moved out of
  // its camera's frame or merged.
  std::vector<std::int32_t> pixels;
  DepthGrid grid;

  std::size_t size() const { return points.size(); }
  Eigen::Vector3f centroid() const;
  // Points and pixels agree: the cloud can be searched by projection.
  bool has_grid() const {
    return grid.width > 0 && grid.height > 0 && pixels.size() == points.size() && !points.empty();
  }
};

// Every valid pixel of `depth_mm` inside `mask` (empty: all valid pixels); `aligned_bgr` (the
// color aligned to depth, may be empty) gives each point its color.
ViewCloud back_project(const cv::Mat& depth_mm, const cv::Mat& mask,
                       const io::Calibration& calibration, const cv::Mat& aligned_bgr = cv::Mat());

// keep[i]: the points kept, in order.
ViewCloud select(const ViewCloud& cloud, const std::vector<bool>& keep);

}  // namespace tb::cloud
