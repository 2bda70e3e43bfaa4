#include "eval/transform_error.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace tb::eval {

double rotation_angle_deg(const Eigen::Matrix3d& R) {
  // atan2 of the sine (from the skew part) and cosine (from the trace): accurate at small angles,
  // where acos((trace - 1) / 2) loses half the digits.
  const Eigen::Vector3d skew(R(2, 1) - R(1, 2), R(0, 2) - R(2, 0), R(1, 0) - R(0, 1));
  const double s = 0.5 * skew.norm();
  const double c = 0.5 * (R.trace() - 1.0);
  return std::atan2(s, c) * 180.0 / 3.14159265358979323846;
}

TransformError transform_error(const Eigen::Matrix4d& T_estimated, const Eigen::Matrix4d& T_true) {
  TransformError e;
  const Eigen::Matrix3d dR =
      T_true.topLeftCorner<3, 3>().transpose() * T_estimated.topLeftCorner<3, 3>();
  e.rotation_deg = rotation_angle_deg(dR);
  e.translation_mm = (T_estimated.topRightCorner<3, 1>() - T_true.topRightCorner<3, 1>()).norm();
  return e;
}

TransformError transform_error_at(const Eigen::Matrix4d& T_estimated, const Eigen::Matrix4d& T_true,
                                  const Eigen::Vector3d& c) {
  TransformError e = transform_error(T_estimated, T_true);
  e.translation_mm = ((T_estimated - T_true) * c.homogeneous()).head<3>().norm();
  return e;
}

}  // namespace tb::eval
