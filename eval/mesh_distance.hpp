#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace tb::eval {

// Exact closest-point queries against a triangle mesh (CGAL's AABB tree behind a plain
// interface). Degenerate (zero-area) triangles are left out; vertices used by no triangle are not
// part of the surface. Queries are thread-safe once built.
class MeshDistance {
 public:
  MeshDistance(const std::vector<Eigen::Vector3f>& vertices,
               const std::vector<Eigen::Vector3i>& faces);
  ~MeshDistance();
  MeshDistance(MeshDistance&&) noexcept;
  MeshDistance& operator=(MeshDistance&&) noexcept;

  // Distance (mm) from `query` to the closest point of the surface.
  double distance(const Eigen::Vector3d& query) const;
  Eigen::Vector3d closest_point(const Eigen::Vector3d& query) const;
  std::size_t triangles() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tb::eval
