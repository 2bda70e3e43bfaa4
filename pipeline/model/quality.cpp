#include "pipeline/model/quality.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

namespace tb::model {
namespace {

constexpr double kDeg = 180.0 / M_PI;

// The rotation's axis, pointing along the camera's +y (down) half-space; zero for no rotation.
Eigen::Vector3d turn_axis(const Eigen::Matrix4d& T) {
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(T.topLeftCorner<3, 3>()));
  if (aa.angle() < 1e-9) return Eigen::Vector3d::Zero();
  return aa.axis().y() < 0.0 ? Eigen::Vector3d(-aa.axis()) : Eigen::Vector3d(aa.axis());
}

}  // namespace

ViewQuality view_quality(const reg::ViewRegistration& v) {
  ViewQuality q;
  q.registered = v.fine.ok();
  if (!q.registered) return q;
  q.overlap_pct = v.fine.overlap_pct;
  q.inlier_rms_mm = v.fine.inlier_rms_mm;
  const Eigen::AngleAxisd aa(Eigen::Matrix3d(v.T_frontal_lateral.topLeftCorner<3, 3>()));
  q.turn_deg = aa.angle() * kDeg;
  const Eigen::Vector3d axis = turn_axis(v.T_frontal_lateral);
  q.axis_tilt_deg = axis.isZero() ? 0.0 : std::acos(std::clamp(axis.y(), -1.0, 1.0)) * kDeg;
  return q;
}

std::string Verdict::text() const {
  std::string out;
  for (const auto& r : reasons) out += (out.empty() ? "" : "; ") + r;
  return out;
}

Verdict assess(const Reconstruction& r, const QualityBounds& b) {
  Verdict v;
  auto flag = [&](std::string reason) { v.reasons.push_back(std::move(reason)); };
  const std::array<std::pair<const char*, const LateralResult*>, 2> sides{
      {{"left", &r.left}, {"right", &r.right}}};
  for (const auto& [name, lr] : sides) {
    const reg::ViewRegistration& reg = lr->registration;
    const ViewQuality q = view_quality(reg);
    if (!q.registered) {
      flag(fmt::format("{}: not registered", name));
      continue;
    }
    if (!(q.overlap_pct >= b.min_overlap_pct))
      flag(fmt::format("{}: overlap {:.0f}% < {:g}%", name, q.overlap_pct, b.min_overlap_pct));
    if (!(q.inlier_rms_mm <= b.max_inlier_rms_mm))
      flag(fmt::format("{}: inlier RMS {:.1f} mm > {:g} mm", name, q.inlier_rms_mm,
                       b.max_inlier_rms_mm));
    if (q.turn_deg < b.min_turn_deg || q.turn_deg > b.max_turn_deg)
      flag(fmt::format("{}: turn {:.0f} deg outside {:g}-{:g} deg", name, q.turn_deg,
                       b.min_turn_deg, b.max_turn_deg));
    if (q.axis_tilt_deg > b.max_axis_tilt_deg)
      flag(fmt::format("{}: turn axis {:.0f} deg off the vertical (> {:g})", name, q.axis_tilt_deg,
                       b.max_axis_tilt_deg));
    if (reg.fine.reason == "no_correspondences" || reg.fine.reason == "time_cap")
      flag(fmt::format("{}: fine stage ended by {}", name, reg.fine.reason));
  }
  const Eigen::Vector3d al = turn_axis(r.left.registration.T_frontal_lateral);
  const Eigen::Vector3d ar = turn_axis(r.right.registration.T_frontal_lateral);
  if (r.left.registration.fine.ok() && r.right.registration.fine.ok() && !al.isZero() &&
      !ar.isZero()) {
    const double angle = std::acos(std::clamp(al.dot(ar), -1.0, 1.0)) * kDeg;
    if (angle > b.max_axes_angle_deg)
      flag(fmt::format("left and right turn axes {:.0f} deg apart (> {:g})", angle,
                       b.max_axes_angle_deg));
  }
  v.suspect = !v.reasons.empty();
  return v;
}

}  // namespace tb::model
