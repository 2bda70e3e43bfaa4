#pragma once

// A breast's volume and nipple on a surface (issue #21's clinical measures): the volume between
// the surface and a chest wall interpolated under the breast from the chest beside it, the way
// breast volumetry on 3D scans does it. Design and measurements: docs/clinical.md.
//
// 1. The breast's base is a closed curve on the surface (`footprint`: where the breast meets the
//    chest). The surface is taken in cylindrical coordinates (t, y, r) about a vertical axis
//    (along `up`): the axis of the circle that best fits, seen from above, this base and the
//    `exclude`d ones (the other breast's), which span the chest from side to side. A torso's
//    cross-section curves away towards the side, which a height field over the base's plane
//    cannot follow.
// 2. The ring: the surface within `ring_mm` of the base, within its heights, not on or under any
//    base (a lower pole hangs over the chest below its fold).
// 3. The wall per 1 mm row: a cubic r(t) through the ring and the base (which weighs
//    `base_weight` times the ring, and is moved by the surface's median offset from it), trimmed,
//    the ring's points that leave the cone |dr| <= 3 mm + 0.7 |dt| from the base's edge dropped
//    (an arm beside the breast, which the base outweighs where it passes); a row that lacks the
//    chest on both sides takes its nearest fitted rows' cubics, moved through its own base
//    edges (no row fitted: a polynomial r(t, y) of degree `wall_degree` over the whole ring).
// 4. The surface is rasterised over the base on a `grid_mm` grid in (t, y), each cell taking the
//    outermost triangle along its ray from the axis; the volume is the integral of
//    (r² − r_wall²) / 2 dθ dy where the surface stands out of the wall.
// 5. The nipple is the sharpest peak (a quadric's weaker curvature within `nipple_scale_mm`,
//    times how far the point stands out of the wall as a fraction of the apex's, averaged over
//    the `nipple_consensus` nearest candidates) among the points `nipple_inset_mm` inside the
//    base standing at least half the highest of them's height out of the wall. The apex (the
//    cell standing out most) is reported too: on a ptotic breast it is the lower pole.
//
// A cell of the base that no triangle covers (a hole) is left out of the volume and counted in
// `covered_pct`.

#include <Eigen/Core>
#include <vector>

namespace tb::eval {

struct BreastVolumeOptions {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();  // the body's vertical (the axis' direction)
  double ring_mm = 25.0;                          // the chest wall's ring outside the base
  double grid_mm = 1.0;                           // the height field's cell
  int wall_degree = 2;                            // of the wall's polynomial r(t, y)
  bool slices = true;            // the wall per horizontal slice (else the polynomial alone)
  double slice_band_mm = 6.0;    // the heights a slice's fit takes in
  double base_weight = 4.0;      // the base curve's weight in the wall's fit, against the ring's
  double nipple_scale_mm = 9.0;  // the reach of the nipple's quadric
  // A peak's score and place: the mean sharpness and position of its nearest candidates.
  std::size_t nipple_consensus = 16;
  // The nipple's candidates lie this far inside the base (at most half the base's inradius).
  double nipple_inset_mm = 25.0;
  // Points the nipple is sought among (e.g. the model's cloud, which its mesh smooths); null:
  // the surface's vertices. Same frame as the surface.
  const std::vector<Eigen::Vector3f>* peak_points = nullptr;
  // Other bases (the other breast's) whose surface the ring leaves out: between two breasts
  // the ring would otherwise climb the neighbour.
  std::vector<std::vector<Eigen::Vector3d>> exclude;
  // The wall's fit drops, twice, the ring points farther from it than 3 robust standard
  // deviations (1.4826 MAD, at least 1 mm): an arm or a fold beside the breast.
  int trim_rounds = 2;
};

struct BreastVolume {
  double volume_mm3 = 0.0;
  Eigen::Vector3d apex = Eigen::Vector3d::Zero();    // the point standing out most from the wall
  double apex_height_mm = 0.0;                       // its height above the wall (radially)
  Eigen::Vector3d nipple = Eigen::Vector3d::Zero();  // the sharpest peak (see above)
  Eigen::Vector3d lowest = Eigen::Vector3d::Zero();  // the lowest point standing 3 mm out
  double covered_pct = 0.0;     // of the base's cells, those the surface covers
  double wall_rms_mm = 0.0;     // the wall's fit to its ring
  std::size_t wall_points = 0;  // vertices in the ring
  double base_offset_mm = 0.0;  // the surface's median radial offset from the given base
  double axis_radius_mm = 0.0;  // the circle's radius (the fallback's 1,000 mm on a flat chest)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  // horizontal, from the axis to the base
};

// Throws std::invalid_argument when the footprint has fewer than 3 points, the surface no
// triangles, `up` lies along the base's normal, or the ring has too few vertices for the wall.
BreastVolume breast_volume(const std::vector<Eigen::Vector3f>& vertices,
                           const std::vector<Eigen::Vector3i>& faces,
                           const std::vector<Eigen::Vector3d>& footprint,
                           const BreastVolumeOptions& options = {});

}  // namespace tb::eval
