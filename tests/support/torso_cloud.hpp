#pragma once

// A fixed pair of registration clouds for tests and benchmarks: the front of a phantom torso
// (neck to hips, breasts included; about 28,000 points of its reference surface) seen from
// 900 mm (camera frame: x right, y down, z forward), and the same cloud moved by a known motion.

#include <Eigen/Core>

#include "pipeline/cloud/point_cloud.hpp"

namespace tb::testing {

const cloud::ViewCloud& phantom_torso_front();

// 4° about a tilted axis through the torso's centroid, then (6, -3, 2) mm: T_source_target.
Eigen::Matrix4d known_torso_motion();

// A rotation by `degrees` about `axis` through `centre`, then the translation `shift` (mm).
Eigen::Matrix4d motion_about(const Eigen::Vector3d& centre, double degrees,
                             const Eigen::Vector3d& axis, const Eigen::Vector3d& shift);

cloud::ViewCloud moved_cloud(const cloud::ViewCloud& c, const Eigen::Matrix4d& T);

}  // namespace tb::testing
