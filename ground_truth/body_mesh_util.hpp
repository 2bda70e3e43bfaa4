#pragma once

// The phantom's mesh-building helpers, shared by the torso (phantom.cpp) and the limbs
// (phantom_limbs.cpp): not part of the generator's interface.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "ground_truth/phantom.hpp"

namespace tb::gt::detail {

// An albedo's 0-255 components, scaled by `factor` and clamped.
std::array<std::uint8_t, 3> rgb(const double c[3], double factor = 1.0);

// A closed tube along a polyline (generalised cylinder), rings oriented by parallel transport,
// ends closed by fans. `flatten` squashes the cross-section along the second ring axis (hands).
BodyMesh tube(const std::vector<Eigen::Vector3d>& path, const std::vector<double>& radii,
              int segments, std::uint8_t label, const std::array<std::uint8_t, 3>& albedo,
              const std::vector<double>& flatten);

// Resamples a polyline at a fixed spacing (by arc length), carrying a per-point value along.
void resample(const std::vector<Eigen::Vector3d>& pts, const std::vector<double>& vals, double step,
              std::vector<Eigen::Vector3d>& out_pts, std::vector<double>& out_vals);

// Catmull–Rom densification of control points (so tubes bend smoothly at the elbow), with a
// per-point value interpolated alongside into `out_v`.
std::vector<Eigen::Vector3d> smooth_path(const std::vector<Eigen::Vector3d>& c, int per_span,
                                         const std::vector<double>& cv, std::vector<double>& out_v);

}  // namespace tb::gt::detail
