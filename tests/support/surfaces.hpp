#pragma once

// Analytic test surfaces with known distances between them (millimetres).

#include <Eigen/Core>
#include <vector>

namespace tb::testing {

struct TestMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
};

// A regular n x n grid over [-half, half]² at height z, triangulated.
TestMesh plane_grid(int n, double half_mm, double z_mm);

// A UV sphere about `centre` (rings x segments, poles included), triangulated.
TestMesh uv_sphere(double radius_mm, int rings, int segments,
                   const Eigen::Vector3d& centre = Eigen::Vector3d::Zero());

// A smooth, asymmetric height field z = f(x, y) on a grid: a torso-like bump with ridges, so rigid
// registration has a unique answer.
TestMesh bumpy_surface(int n, double half_mm);

}  // namespace tb::testing
