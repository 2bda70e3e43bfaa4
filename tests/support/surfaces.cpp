#include "tests/support/surfaces.hpp"

#include <cmath>

namespace tb::testing {
namespace {
constexpr double kPi = 3.14159265358979323846;

void grid_faces(TestMesh& m, int n) {
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const int a = i * n + j, b = a + 1, c = a + n, d = c + 1;
      m.faces.emplace_back(a, c, b);
      m.faces.emplace_back(b, c, d);
    }
  }
}
}  // namespace

TestMesh plane_grid(int n, double half_mm, double z_mm) {
  TestMesh m;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      m.vertices.emplace_back(static_cast<float>(-half_mm + 2 * half_mm * j / (n - 1)),
                              static_cast<float>(-half_mm + 2 * half_mm * i / (n - 1)),
                              static_cast<float>(z_mm));
    }
  }
  grid_faces(m, n);
  return m;
}

TestMesh uv_sphere(double r, int rings, int segments, const Eigen::Vector3d& c) {
  TestMesh m;
  m.vertices.emplace_back((c + Eigen::Vector3d(0, r, 0)).cast<float>());
  for (int i = 1; i < rings; ++i) {
    const double th = kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * kPi * j / segments;
      m.vertices.emplace_back((c + r * Eigen::Vector3d(std::sin(th) * std::cos(ph), std::cos(th),
                                                       std::sin(th) * std::sin(ph)))
                                  .cast<float>());
    }
  }
  m.vertices.emplace_back((c + Eigen::Vector3d(0, -r, 0)).cast<float>());
  const int south = static_cast<int>(m.vertices.size()) - 1;
  auto ring = [segments](int i, int j) { return 1 + (i - 1) * segments + (j % segments); };
  for (int j = 0; j < segments; ++j) m.faces.emplace_back(0, ring(1, j + 1), ring(1, j));
  for (int i = 1; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      m.faces.emplace_back(ring(i, j), ring(i, j + 1), ring(i + 1, j));
      m.faces.emplace_back(ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j));
    }
  }
  for (int j = 0; j < segments; ++j)
    m.faces.emplace_back(south, ring(rings - 1, j), ring(rings - 1, j + 1));
  return m;
}

TestMesh bumpy_surface(int n, double half_mm) {
  TestMesh m;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = -half_mm + 2 * half_mm * j / (n - 1);
      const double y = -half_mm + 2 * half_mm * i / (n - 1);
      const double z = 60.0 * std::exp(-(x * x + 0.6 * y * y) / (2 * 90.0 * 90.0)) +
                       12.0 * std::sin(x / 37.0) * std::cos(y / 53.0) + 0.0004 * x * y + 0.05 * x;
      m.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z));
    }
  }
  grid_faces(m, n);
  return m;
}

}  // namespace tb::testing
