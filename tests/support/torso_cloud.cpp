#include "tests/support/torso_cloud.hpp"

#include <Eigen/Geometry>

#include "ground_truth/phantom.hpp"
#include "ground_truth/rng.hpp"

namespace tb::testing {

const cloud::ViewCloud& phantom_torso_front() {
  static const cloud::ViewCloud c = [] {
    gt::Rng rng(11);
    const gt::Phantom phantom(gt::sample_body_params(rng), gt::BreathingParams{});
    const gt::BodyMesh m = phantom.reference_surface(0.0, 0.0, 280, 200);
    cloud::ViewCloud out;
    for (std::size_t i = 0; i < m.vertices.size(); i += 2) {
      const auto& v = m.vertices[i];
      if (v.z() < 0.0f) continue;  // the front half
      out.points.emplace_back(-v.x(), 1250.0f - v.y(), 900.0f - v.z());
    }
    return out;
  }();
  return c;
}

Eigen::Matrix4d motion_about(const Eigen::Vector3d& centre, double degrees,
                             const Eigen::Vector3d& axis, const Eigen::Vector3d& shift) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(degrees * M_PI / 180.0, axis.normalized()).toRotationMatrix();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = centre + shift - R * centre;
  return T;
}

Eigen::Matrix4d known_torso_motion() {
  return motion_about(phantom_torso_front().centroid().cast<double>(), 4.0,
                      Eigen::Vector3d(0.2, 1.0, 0.1), Eigen::Vector3d(6.0, -3.0, 2.0));
}

cloud::ViewCloud moved_cloud(const cloud::ViewCloud& c, const Eigen::Matrix4d& T) {
  cloud::ViewCloud out;
  for (const auto& p : c.points)
    out.points.push_back((T * p.cast<double>().homogeneous()).head<3>().cast<float>());
  return out;
}

}  // namespace tb::testing
