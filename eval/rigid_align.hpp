#pragma once

// Fine rigid alignment of a reference surface onto a model before measuring, for data without a
// known reference-to-model transform. Point-to-plane ICP (Chen & Medioni; linearised step solved
// in closed form) against target normals estimated by PCA over k nearest neighbours, with trimmed
// correspondences: pairs farther than `trim_factor` times the median pair distance are left out of
// each step, so parts present in only one surface do not drag the fit.

#include <Eigen/Geometry>
#include <memory>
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
  double median_mm = 0.0;  // median distance of the (sampled) source points at the end
};

class NearestNeighbors;

// A target cloud prepared for align_rigid: its k-d tree and PCA normals, built once for any
// number of alignments.
class RigidTarget {
 public:
  explicit RigidTarget(std::vector<Eigen::Vector3f> points, std::size_t normal_neighbors = 12);
  ~RigidTarget();
  const std::vector<Eigen::Vector3f>& points() const { return points_; }
  const NearestNeighbors& tree() const { return *tree_; }
  const std::vector<Eigen::Vector3d>& normals() const { return normals_; }

 private:
  std::vector<Eigen::Vector3f> points_;
  std::unique_ptr<NearestNeighbors> tree_;
  std::vector<Eigen::Vector3d> normals_;
};

// Aligns `source` onto `target` (both used as clouds), starting from `T_init`.
AlignResult align_rigid(const std::vector<Eigen::Vector3f>& source,
                        const std::vector<Eigen::Vector3f>& target,
                        const Eigen::Matrix4d& T_init = Eigen::Matrix4d::Identity(),
                        const AlignOptions& options = {});
AlignResult align_rigid(const std::vector<Eigen::Vector3f>& source, const RigidTarget& target,
                        const Eigen::Matrix4d& T_init = Eigen::Matrix4d::Identity(),
                        const AlignOptions& options = {});

// A coarse start for surfaces in unrelated frames (a reference scan in its scanner's frame, a
// view in its camera's): the source's principal axes are turned onto the target's, the centroids
// made to meet, and the turn about the longest axis searched in `yaw_steps` steps, with that axis
// either way up. The `refined_starts` candidates where ~500 source points lie nearest the target
// (median) are refined by a short trimmed ICP on `trial_points` of the source; the one with the
// lowest median distance then by align_rigid with `fine`.
struct CoarseOptions {
  int yaw_steps = 24;
  int refined_starts = 6;
  int trial_iterations = 15;
  std::size_t trial_points = 2000;
};
AlignResult align_by_principal_axes(const std::vector<Eigen::Vector3f>& source,
                                    const RigidTarget& target, const AlignOptions& fine = {},
                                    const CoarseOptions& coarse = {});

// Applies a rigid transform to points.
std::vector<Eigen::Vector3f> transformed(const std::vector<Eigen::Vector3f>& points,
                                         const Eigen::Matrix4d& T);

}  // namespace tb::eval
