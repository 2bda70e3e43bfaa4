#include "pipeline/io/camera_model.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <mutex>
#include <utility>

namespace tb::io {

bool Intrinsics::has_distortion() const {
  for (const double d : distortion) {
    if (d != 0.0) return true;
  }
  return false;
}

CameraModel::CameraModel(const Intrinsics& intrinsics)
    : k_(intrinsics), distorted_(intrinsics.has_distortion()), max_r2_(0.0) {
  // The image corners' rays, with 30 % of margin in radius.
  for (const double u : {-0.5, k_.width - 0.5}) {
    for (const double v : {-0.5, k_.height - 0.5}) {
      max_r2_ = std::max(max_r2_, pixel_ray(u, v).squaredNorm());
    }
  }
  max_r2_ *= 1.3 * 1.3;
}

bool CameraModel::project_in_model(const Eigen::Vector3d& p, Eigen::Vector2d& pixel) const {
  if (p.z() <= 0.0) return false;
  const Eigen::Vector2d xy(p.x() / p.z(), p.y() / p.z());
  if (xy.squaredNorm() > max_r2_) return false;
  pixel = project(p);
  return true;
}

Eigen::Vector2d CameraModel::distort(const Eigen::Vector2d& xy) const {
  const auto& d = k_.distortion;
  const double x = xy.x();
  const double y = xy.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + r2 * (d[0] + r2 * (d[1] + r2 * d[4]));
  const double xd = x * radial + 2.0 * d[2] * x * y + d[3] * (r2 + 2.0 * x * x);
  const double yd = y * radial + d[2] * (r2 + 2.0 * y * y) + 2.0 * d[3] * x * y;
  return {xd, yd};
}

Eigen::Vector2d CameraModel::undistort(const Eigen::Vector2d& xy_distorted) const {
  if (!distorted_) return xy_distorted;
  // Gauss–Newton on distort(p) = target with a numerical Jacobian; starts at the target,
  // which is close for the mild distortion of real lenses inside the image.
  Eigen::Vector2d p = xy_distorted;
  constexpr double h = 1e-7;
  for (int it = 0; it < 30; ++it) {
    const Eigen::Vector2d f = distort(p) - xy_distorted;
    if (f.norm() < 1e-14) break;
    Eigen::Matrix2d J;
    J.col(0) = (distort(p + Eigen::Vector2d(h, 0)) - distort(p - Eigen::Vector2d(h, 0))) / (2 * h);
    J.col(1) = (distort(p + Eigen::Vector2d(0, h)) - distort(p - Eigen::Vector2d(0, h))) / (2 * h);
    const Eigen::Vector2d step = J.fullPivLu().solve(f);
    if (!step.allFinite()) break;
    p -= step;
  }
  return p;
}

Eigen::Vector2d CameraModel::project(const Eigen::Vector3d& p) const {
  const Eigen::Vector2d undistorted(p.x() / p.z(), p.y() / p.z());
  const Eigen::Vector2d xy = distorted_ ? distort(undistorted) : undistorted;
  return {k_.fx * xy.x() + k_.cx, k_.fy * xy.y() + k_.cy};
}

Eigen::Vector2d CameraModel::pixel_ray(double u, double v) const {
  return undistort(Eigen::Vector2d((u - k_.cx) / k_.fx, (v - k_.cy) / k_.fy));
}

Eigen::Vector3d CameraModel::back_project(double u, double v, double z_mm) const {
  const Eigen::Vector2d r = pixel_ray(u, v);
  return {r.x() * z_mm, r.y() * z_mm, z_mm};
}

bool CameraModel::in_image(const Eigen::Vector2d& px) const {
  return px.x() >= -0.5 && px.y() >= -0.5 && px.x() < k_.width - 0.5 && px.y() < k_.height - 0.5;
}

DepthRayTable::DepthRayTable(const CameraModel& camera)
    : width_(camera.intrinsics().width), height_(camera.intrinsics().height) {
  rays_.resize(static_cast<std::size_t>(width_) * height_);
  unit_rays_.resize(rays_.size());
  for (int v = 0; v < height_; ++v) {
    for (int u = 0; u < width_; ++u) {
      const Eigen::Vector2d r = camera.pixel_ray(u, v);
      rays_[static_cast<std::size_t>(v) * width_ + u] = r.cast<float>();
      unit_rays_[static_cast<std::size_t>(v) * width_ + u] =
          Eigen::Vector3d(r.x(), r.y(), 1.0).normalized().cast<float>();
    }
  }
}

std::shared_ptr<const DepthRayTable> DepthRayTable::shared(const CameraModel& camera) {
  const Intrinsics& k = camera.intrinsics();
  auto same = [&](const Intrinsics& o) {
    return o.width == k.width && o.height == k.height && o.fx == k.fx && o.fy == k.fy &&
           o.cx == k.cx && o.cy == k.cy && o.distortion == k.distortion;
  };
  static std::mutex mutex;
  static std::vector<std::pair<Intrinsics, std::shared_ptr<const DepthRayTable>>> tables;
  {
    const std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [intrinsics, table] : tables) {
      if (same(intrinsics)) return table;
    }
  }
  auto table = std::make_shared<const DepthRayTable>(camera);  // outside the lock: ~0.2 s
  const std::lock_guard<std::mutex> lock(mutex);
  for (const auto& [intrinsics, existing] : tables) {
    if (same(intrinsics)) return existing;  // another thread built it meanwhile
  }
  if (tables.size() >= 16) tables.erase(tables.begin());  // bounded: calibrations are few
  tables.emplace_back(k, table);
  return table;
}

}  // namespace tb::io
