#pragma once

// A breast's volume and apex on a surface (issue #21's clinical measures): the volume between the
// surface and a chest wall fitted under the breast, the way breast volumetry on 3D scans does it
// (the wall interpolated from the chest around the breast). Design: docs/clinical.md.
//
// 1. The breast's base is a closed curve on the surface (`footprint`, e.g. along the
//    infra-mammary fold and the breast's edge). Its best-fit plane gives a local frame: u, v in
//    the plane, h along its normal, turned to the side the breast stands out on.
// 2. The chest wall is the quadratic height field h = a + b u + c v + d u² + e u v + f v² fitted
//    (least squares) to the surface's vertices in a ring `ring_mm` wide just outside the base.
// 3. The surface is rasterised over the base as a height field on a `grid_mm` grid (the
//    outermost triangle over each cell: the front, on a closed scan); the volume sums the
//    heights above the wall, the apex is the highest cell.
//
// A cell of the base that no triangle covers (a hole) is left out of the volume and counted in
// `covered_pct`.

#include <Eigen/Core>
#include <vector>

namespace tb::eval {

struct BreastVolumeOptions {
  double ring_mm = 25.0;  // the chest wall's ring outside the base
  double grid_mm = 1.0;   // the height field's cell
  // Other bases (the other breast's) whose surface the ring leaves out: between two breasts
  // the ring would otherwise climb the neighbour.
  std::vector<std::vector<Eigen::Vector3d>> exclude;
  // The wall's fit drops, twice, the ring points farther from it than 3 robust standard
  // deviations (1.4826 MAD, at least 1 mm): an arm or a fold beside the breast.
  int trim_rounds = 2;
};

struct BreastVolume {
  double volume_mm3 = 0.0;
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();  // the point standing out most from the wall
  double apex_height_mm = 0.0;                     // its height above the wall (projection)
  double covered_pct = 0.0;                        // of the base's cells, those the surface covers
  double wall_rms_mm = 0.0;                        // the wall's fit to its ring
  std::size_t wall_points = 0;                     // vertices in the ring
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // the base plane's, towards the breast
};

// Throws std::invalid_argument when the footprint has fewer than 3 points, the surface no
// triangles, or the ring fewer than 6 vertices (no wall can be fitted).
BreastVolume breast_volume(const std::vector<Eigen::Vector3f>& vertices,
                           const std::vector<Eigen::Vector3i>& faces,
                           const std::vector<Eigen::Vector3d>& footprint,
                           const BreastVolumeOptions& options = {});

}  // namespace tb::eval
