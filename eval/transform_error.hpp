#pragma once

#include <Eigen/Core>

namespace tb::eval {

struct TransformError {
  double rotation_deg = 0.0;    // geodesic angle of R_true^T R_est
  double translation_mm = 0.0;  // |t_est - t_true|
};

// Error of an estimated rigid transform against the true one (both T_target_source, mm).
TransformError transform_error(const Eigen::Matrix4d& T_estimated, const Eigen::Matrix4d& T_true);

// As above, with the translation error measured where the object is: |T_est c - T_true c|, the
// distance between where the two transforms put the point `centre` (e.g. the moving cloud's
// centroid). The plain difference of translation parts depends on the frame's origin: for a body
// 0.9 m from the camera every degree of rotation error adds about 16 mm to it.
TransformError transform_error_at(const Eigen::Matrix4d& T_estimated, const Eigen::Matrix4d& T_true,
                                  const Eigen::Vector3d& centre);

// Geodesic angle (degrees) of a rotation matrix, robust near 0 and 180 degrees.
double rotation_angle_deg(const Eigen::Matrix3d& R);

}  // namespace tb::eval
