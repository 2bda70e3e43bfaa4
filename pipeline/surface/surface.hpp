#pragma once

// A surface from the merged model (issue #21, thesis §5.4 / §6.1: "a mesh for a complete surface
// of the model"): CGAL's advancing-front surface reconstruction (Cohen-Steiner & Da, 2004) on the
// cloud thinned to a voxel grid. Why advancing front and not Poisson: the Kinect sees the front
// and the sides of the torso only; Poisson closes a watertight surface over the unseen back and
// the gaps between arm and torso, which would be measured as if it were data, while the advancing
// front interpolates the points it has and leaves what it has no points for open (holes are
// measured, not invented). A facet whose perimeter exceeds max_perimeter_mm is refused, so that it
// does not bridge the gap between an arm and the torso. Design: docs/surface.md.

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "pipeline/io/ply.hpp"

namespace tb::surface {

struct SurfaceOptions {
  double voxel_mm = 3.0;  // one point (the centroid) per voxel of this side
  // Jet smoothing (CGAL: each point onto the quadric fitted to its k nearest neighbours; 0:
  // off). Three views registered within a few mm leave a layer of points a few mm thick, which
  // the advancing front, interpolating every point, turns into folds and holes.
  int smooth_neighbors = 24;
  double max_perimeter_mm = 36.0;   // no facet longer round: 4 voxels a side
  double radius_ratio_bound = 5.0;  // CGAL's default: refuses slivers
  double beta = 0.52;               // CGAL's default (about 30 degrees): the sharpest fold kept

  void validate() const;  // throws std::invalid_argument naming the parameter
};

struct SurfaceStats {
  std::size_t input_points = 0, thinned_points = 0;
  std::size_t triangles = 0;
  double area_mm2 = 0.0;
  std::size_t holes = 0;       // boundary loops other than the longest (the outer edge)
  double hole_area_mm2 = 0.0;  // their area, each closed by a fan from its centroid
  double outer_boundary_mm = 0.0;
  double time_ms = 0.0;
};

// The mesh (vertices, triangles and per-vertex normals), every connected part oriented so that
// most of its normals face the camera at the origin of the model's frame (the frontal camera's):
// outward on a body seen from outside. Throws std::invalid_argument for fewer than 4 points.
io::Mesh reconstruct_surface(const std::vector<Eigen::Vector3f>& points,
                             const SurfaceOptions& options, SurfaceStats* stats = nullptr);

// Boundary loops of a triangle mesh (edges used by one triangle), the holes among them and their
// area, and the mesh's area; fills those fields of `stats`.
void measure_boundary(const io::Mesh& mesh, SurfaceStats& stats);

// Points spread over the triangles in proportion to their area, about one per `spacing_mm`²
// (deterministic: a fixed barycentric lattice per triangle, at least its centroid), so that a
// distance averaged over them is an average over the surface rather than over its vertices.
std::vector<Eigen::Vector3f> sample_surface(const io::Mesh& mesh, double spacing_mm);

}  // namespace tb::surface
