#pragma once

// The registration core's local surface fits (docs/registration_core.md, "One registration", step
// 2-3): PCA normals, Segal's plane covariances and plane offsets from a k-d tree's neighbours or a
// depth grid's pixel window, and the projective matcher. Internal to the core: align (icp_core.cpp)
// is their caller; the public entry points are grid_normals, grid_pca_normals and pca_normals in
// icp_core.hpp.

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <vector>

#include "eval/nearest.hpp"
#include "pipeline/cloud/point_cloud.hpp"

namespace tb::reg::core::detail {

// The PCA normal, covariance (and plane offset) of each point `which` of `points` from its k
// nearest neighbours in `tree`, into the vectors sized to the cloud.
void normals_of(const eval::NearestNeighbors& tree, const std::vector<Eigen::Vector3f>& points,
                const std::vector<std::size_t>& which, int k, double epsilon,
                std::vector<Eigen::Vector3d>& normals, std::vector<Eigen::Matrix3d>* covariances,
                std::vector<double>* offsets = nullptr);

// A cloud's grid as a pixel -> point index map (-1: no point there).
std::vector<std::int32_t> pixel_map(const cloud::ViewCloud& c);

// The target's grid for projective association: a source point moved into the target's frame
// is projected (pinhole), and its pair is the nearest target point among the window's pixels.
class ProjectiveMatcher {
 public:
  ProjectiveMatcher(const cloud::ViewCloud& target, int window)
      : t_(target), map_(pixel_map(target)), r_(std::max(0, window)) {}

  const std::vector<std::int32_t>& map() const { return map_; }

  // Index of the nearest target point and its squared distance; -1 when none is in the window.
  long nearest(const Eigen::Vector3f& q, float& d2) const {
    d2 = INFINITY;
    if (!(q.z() > 1e-3f)) return -1;
    const cloud::DepthGrid& g = t_.grid;
    const long u = std::lround(g.fx * q.x() / q.z() + g.cx);
    const long v = std::lround(g.fy * q.y() / q.z() + g.cy);
    long best = -1;
    for (long y = std::max(0L, v - r_); y <= std::min<long>(g.height - 1, v + r_); ++y) {
      for (long x = std::max(0L, u - r_); x <= std::min<long>(g.width - 1, u + r_); ++x) {
        const std::int32_t j = map_[static_cast<std::size_t>(y * g.width + x)];
        if (j < 0) continue;
        const float d = (t_.points[static_cast<std::size_t>(j)] - q).squaredNorm();
        if (d < d2) {
          d2 = d;
          best = j;
        }
      }
    }
    return best;
  }

 private:
  const cloud::ViewCloud& t_;
  std::vector<std::int32_t> map_;
  long r_;
};

// grid_normals on a pixel map already made (the projective matcher's).
std::vector<Eigen::Vector3d> grid_normals_on(const cloud::ViewCloud& c,
                                             const std::vector<std::int32_t>& map,
                                             std::vector<Eigen::Matrix3d>* covariances,
                                             double covariance_epsilon);

// The grid PCA normals of the points `which` (null: every point), into `normals` (and
// `covariances`, `offsets`), which are sized to the cloud; the other entries are left as they are.
void grid_pca_into(const cloud::ViewCloud& c, const std::vector<std::int32_t>& map, int radius,
                   double covariance_epsilon, const std::vector<std::size_t>* which,
                   std::vector<Eigen::Vector3d>& normals, std::vector<Eigen::Matrix3d>* covariances,
                   std::vector<double>* offsets = nullptr);

// As grid_pca_into into fresh vectors: `which` only (the others keep a zero normal), or every
// point.
std::vector<Eigen::Vector3d> grid_pca_normals_on(const cloud::ViewCloud& c,
                                                 const std::vector<std::int32_t>& map, int radius,
                                                 std::vector<Eigen::Matrix3d>* covariances,
                                                 double covariance_epsilon,
                                                 const std::vector<std::size_t>* which = nullptr);

}  // namespace tb::reg::core::detail
