#pragma once

#include <Eigen/Core>

namespace tb::eval {

struct TransformError {
  double rotation_deg = 0.0;    // geodesic angle of R_true^T R_est
  double translation_mm = 0.0;  // |t_est - t_true|
};

// Error of an estimated rigid transform against the true one (both T_target_source, mm).
TransformError transform_error(const Eigen::Matrix4d& T_estimated, const Eigen::Matrix4d& T_true);

// Geodesic angle (degrees) of a rotation matrix, robust near 0 and 180 degrees.
double rotation_angle_deg(const Eigen::Matrix3d& R);

}  // namespace tb::eval
