#pragma once

// Fine rigid alignment of a reference surface onto a model before measuring, for data without a
// known reference-to-model transform. Point-to-plane ICP (Chen & Medioni; linearised step solved
// in closed form) against target normals estimated by PCA over k nearest neighbours, with trimmed
// correspondences: pairs farther than `trim_factor` times the median pair distance are left out of
// each step, so parts present in only one surface do not drag the fit.

#include <Eigen/Geometry>
#include <vector>

namespace tb::eval {

struct AlignOptions {
  int max_iterations = 100;
  double trim_factor = 3.0;  // keep pairs with d <= trim_factor * median(d)
  // Stop when a step moves every point less than this; 1 µm sits above the float resolution of
  // coordinates near 1 m (~6e-5 mm), where nearest-neighbour switching leaves a tiny jitter.
  double min_step_mm = 1e-3;
  std::size_t normal_neighbors = 12;      // k for the PCA normals of the target
  std::size_t max_source_points = 50000;  // source subsampled evenly above this, for speed
};

struct AlignResult {
  Eigen::Matrix4d T_target_source = Eigen::Matrix4d::Identity();
  int iterations = 0;
  bool converged = false;      // step below min_step_mm before max_iterations
  double inlier_rms_mm = 0.0;  // RMS point-to-point distance of the kept pairs at the end
  std::size_t inliers = 0;
};

// Aligns `source` onto `target` (both used as clouds), starting from `T_init`.
AlignResult align_rigid(const std::vector<Eigen::Vector3f>& source,
                        const std::vector<Eigen::Vector3f>& target,
                        const Eigen::Matrix4d& T_init = Eigen::Matrix4d::Identity(),
                        const AlignOptions& options = {});

// Applies a rigid transform to points.
std::vector<Eigen::Vector3f> transformed(const std::vector<Eigen::Vector3f>& points,
                                         const Eigen::Matrix4d& T);

}  // namespace tb::eval
