#include "ground_truth/body_mesh_util.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ground_truth/math_util.hpp"

namespace tb::gt::detail {

std::array<std::uint8_t, 3> rgb(const double c[3], double factor) {
  return {static_cast<std::uint8_t>(std::clamp(c[0] * factor, 0.0, 255.0)),
          static_cast<std::uint8_t>(std::clamp(c[1] * factor, 0.0, 255.0)),
          static_cast<std::uint8_t>(std::clamp(c[2] * factor, 0.0, 255.0))};
}

BodyMesh tube(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& radii,
              int segments, std::uint8_t label, const std::array<std::uint8_t, 3>& albedo,
              const std::vector<double>& flatten) {
  BodyMesh m;
  const std::size_t rings = path.size();
  Eigen::Vector3d t0 = (path[1] - path[0]).normalized();
  Eigen::Vector3d u = t0.unitOrthogonal();
  std::vector<double> cos_j(static_cast<std::size_t>(segments)),
      sin_j(cos_j.size());  // the same on every ring
  for (int j = 0; j < segments; ++j) {
    const double ang = 2 * kPi * j / segments;
    cos_j[static_cast<std::size_t>(j)] = std::cos(ang);
    sin_j[static_cast<std::size_t>(j)] = std::sin(ang);
  }
  m.vertices.reserve(rings * static_cast<std::size_t>(segments) + 2);
  m.normals.reserve(m.vertices.capacity());
  for (std::size_t i = 0; i < rings; ++i) {
    const Eigen::Vector3d t =
        (i + 1 < rings ? path[i + 1] - path[i] : path[i] - path[i - 1]).normalized();
    u = (u - u.dot(t) * t).normalized();  // parallel transport
    const Eigen::Vector3d w = t.cross(u);
    for (int j = 0; j < segments; ++j) {
      const double c = cos_j[static_cast<std::size_t>(j)], s = sin_j[static_cast<std::size_t>(j)];
      const Eigen::Vector3d dir = c * u + s * w * flatten[i];
      const Eigen::Vector3d nrm = (c * u + s * w / std::max(0.2, flatten[i])).normalized();
      m.vertices.push_back((path[i] + radii[i] * dir).cast<float>());
      m.normals.push_back(nrm.cast<float>());
    }
  }
  for (std::size_t i = 0; i + 1 < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const int a = static_cast<int>(i) * segments + j;
      const int b = static_cast<int>(i) * segments + (j + 1) % segments;
      m.faces.emplace_back(a, a + segments, b);
      m.faces.emplace_back(b, a + segments, b + segments);
    }
  }
  // End caps.
  for (const bool first : {true, false}) {
    const std::size_t ring = first ? 0 : rings - 1;
    const Eigen::Vector3d t =
        first ? (path[0] - path[1]).normalized() : (path[rings - 1] - path[rings - 2]).normalized();
    const int c = static_cast<int>(m.vertices.size());
    m.vertices.push_back(path[ring].cast<float>());
    m.normals.push_back(t.cast<float>());
    for (int j = 0; j < segments; ++j) {
      const int a = static_cast<int>(ring) * segments + j;
      const int b = static_cast<int>(ring) * segments + (j + 1) % segments;
      if (first)
        m.faces.emplace_back(c, b, a);
      else
        m.faces.emplace_back(c, a, b);
    }
  }
  m.labels.assign(m.vertices.size(), label);
  m.albedo.assign(m.vertices.size(), albedo);
  return m;
}

void resample(const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& vals, double step,
              std::vector<Eigen::Vector3d>& out_pts, std::vector<double>& out_vals) {
  std::vector<double> s(pts.size(), 0.0);
  for (std::size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + (pts[i] - pts[i - 1]).norm();
  const int n = std::max(2, static_cast<int>(std::ceil(s.back() / step)) + 1);
  out_pts.clear();
  out_vals.clear();
  std::size_t k = 0;
  for (int i = 0; i < n; ++i) {
    const double target = s.back() * i / (n - 1);
    while (k + 2 < pts.size() && s[k + 1] < target) ++k;
    const double t = std::clamp((target - s[k]) / std::max(1e-9, s[k + 1] - s[k]), 0.0, 1.0);
    out_pts.push_back(pts[k] + t * (pts[k + 1] - pts[k]));
    out_vals.push_back(vals[k] + t * (vals[k + 1] - vals[k]));
  }
}

std::vector<Eigen::Vector3d> smooth_path(const std::vector<Eigen::Vector3d>& c, int per_span,
                                         const std::vector<double>& cv,
                                         std::vector<double>& out_v) {
  std::vector<Eigen::Vector3d> out;
  out_v.clear();
  for (std::size_t i = 0; i + 1 < c.size(); ++i) {
    const Eigen::Vector3d p0 = c[i == 0 ? 0 : i - 1], p1 = c[i], p2 = c[i + 1],
                          p3 = c[std::min(i + 2, c.size() - 1)];
    for (int k = 0; k < per_span; ++k) {
      const double t = static_cast<double>(k) / per_span;
      const double t2 = t * t, t3 = t2 * t;
      out.push_back(0.5 * ((2 * p1) + (-p0 + p2) * t + (2 * p0 - 5 * p1 + 4 * p2 - p3) * t2 +
                           (-p0 + 3 * p1 - 3 * p2 + p3) * t3));
      out_v.push_back(cv[i] + t * (cv[i + 1] - cv[i]));
    }
  }
  out.push_back(c.back());
  out_v.push_back(cv.back());
  return out;
}

}  // namespace tb::gt::detail
