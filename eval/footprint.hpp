#pragma once

// Where a reference scan ends. A model point whose closest point on the reference lies on the
// reference's boundary (an edge used by one triangle) is outside the reference's footprint — an
// arm, the neck, the abdomen below the scan — and its distance measures coverage, not
// registration. Restricting model->reference to the other points makes it measure distortion.

#include <Eigen/Core>
#include <memory>
#include <vector>

namespace tb::eval {

class NearestNeighbors;

class MeshFootprint {
 public:
  // The boundary edges of the mesh, sampled every `spacing_mm` at most; a surface point within
  // `margin_mm` of a sample is on the boundary.
  MeshFootprint(const std::vector<Eigen::Vector3f>& vertices,
                const std::vector<Eigen::Vector3i>& faces, double margin_mm = 1.0,
                double spacing_mm = 0.5);
  ~MeshFootprint();
  MeshFootprint(MeshFootprint&&) noexcept;
  MeshFootprint& operator=(MeshFootprint&&) noexcept;

  // Whether `surface_point` (a point of the mesh, e.g. a closest point) lies on its boundary.
  bool on_boundary(const Eigen::Vector3d& surface_point) const;
  std::size_t boundary_edges() const { return edges_; }
  double margin_mm() const { return margin_; }

 private:
  std::unique_ptr<NearestNeighbors> samples_;  // null: a closed mesh, no boundary
  std::size_t edges_ = 0;
  double margin_ = 1.0;
};

}  // namespace tb::eval
