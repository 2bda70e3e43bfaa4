#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <vector>

namespace tb::io {

// Pinhole intrinsics with Brown–Conrady distortion, OpenCV's order (k1, k2, p1, p2, k3).
struct Intrinsics {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  std::array<double, 5> distortion{};  // k1 k2 p1 p2 k3

  bool has_distortion() const;
};

// A camera: x right, y down, z forward (OpenCV); points in millimetres.
class CameraModel {
 public:
  explicit CameraModel(const Intrinsics& intrinsics);

  const Intrinsics& intrinsics() const { return k_; }

  // Normalised undistorted image coordinates -> normalised distorted ones.
  Eigen::Vector2d distort(const Eigen::Vector2d& xy) const;
  // Inverse of distort() by Gauss–Newton (exact to ~1e-12 inside the image for sane models).
  Eigen::Vector2d undistort(const Eigen::Vector2d& xy_distorted) const;

  // Camera-frame point -> pixel (u right, v down). Requires z > 0.
  Eigen::Vector2d project(const Eigen::Vector3d& p) const;
  // As project(), but false for points whose ray lies well outside the field of view, where a
  // polynomial distortion model stops being monotonic and would fold them back into the image
  // (Burrus's k3 = -1.3 does so beyond ~45°).
  bool project_in_model(const Eigen::Vector3d& p, Eigen::Vector2d& pixel) const;
  // Pixel and depth along z (mm) -> camera-frame point (mm).
  Eigen::Vector3d back_project(double u, double v, double z_mm) const;
  // The normalised ray (x/z, y/z) of a pixel centre.
  Eigen::Vector2d pixel_ray(double u, double v) const;

  bool in_image(const Eigen::Vector2d& px) const;

 private:
  Intrinsics k_;
  bool distorted_;
  double max_r2_;  // squared normalised radius up to which the model is trusted
};

// Precomputed undistorted rays for every pixel of a depth camera: back-projection of a whole
// depth map without repeating the iterative undistortion per frame.
class DepthRayTable {
 public:
  explicit DepthRayTable(const CameraModel& camera);

  // The table of `camera`'s intrinsics, built on first use and kept: every view of every
  // patient of a dataset usually shares one calibration, and a table costs ~0.2 s of iterative
  // undistortion. Thread-safe; the table is immutable.
  static std::shared_ptr<const DepthRayTable> shared(const CameraModel& camera);

  int width() const { return width_; }
  int height() const { return height_; }
  // Point for pixel (u, v) at depth z_mm.
  Eigen::Vector3f point(int u, int v, float z_mm) const {
    const Eigen::Vector2f& r = rays_[static_cast<std::size_t>(v) * width_ + u];
    return {r.x() * z_mm, r.y() * z_mm, z_mm};
  }
  // The unit vector along pixel (u, v)'s ray.
  const Eigen::Vector3f& unit_ray(int u, int v) const {
    return unit_rays_[static_cast<std::size_t>(v) * width_ + u];
  }

 private:
  int width_;
  int height_;
  std::vector<Eigen::Vector2f> rays_;
  std::vector<Eigen::Vector3f> unit_rays_;
};

}  // namespace tb::io
