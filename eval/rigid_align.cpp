#include "eval/rigid_align.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <utility>

#include "eval/nearest.hpp"
#include "eval/summary.hpp"

namespace tb::eval {
namespace {

// Unit normals of `points` by PCA over k nearest neighbours (direction sign is irrelevant to the
// point-to-plane residual).
std::vector<Eigen::Vector3d> pca_normals(const std::vector<Eigen::Vector3f>& points,
                                         const NearestNeighbors& nn, std::size_t k) {
  std::vector<Eigen::Vector3d> normals(points.size(), Eigen::Vector3d::Zero());
  const auto n = static_cast<long>(points.size());
#pragma omp parallel for schedule(static, 256)
  for (long i = 0; i < n; ++i) {
    const auto idx = nn.knn(points[static_cast<std::size_t>(i)], k);
    if (idx.size() < 3) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto j : idx) mean += points[j].cast<double>();
    mean /= static_cast<double>(idx.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto j : idx) {
      const Eigen::Vector3d d = points[j].cast<double>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
    normals[static_cast<std::size_t>(i)] = eig.eigenvectors().col(0);  // smallest eigenvalue
  }
  return normals;
}

}  // namespace

std::vector<Eigen::Vector3f> transformed(const std::vector<Eigen::Vector3f>& points,
                                         const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  std::vector<Eigen::Vector3f> out(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    out[i] = (R * points[i].cast<double>() + t).cast<float>();
  }
  return out;
}

RigidTarget::RigidTarget(std::vector<Eigen::Vector3f> points, std::size_t normal_neighbors)
    : points_(std::move(points)),
      tree_(std::make_unique<NearestNeighbors>(points_)),
      normals_(pca_normals(points_, *tree_, normal_neighbors)) {}

RigidTarget::~RigidTarget() = default;

AlignResult align_rigid(const std::vector<Eigen::Vector3f>& source,
                        const std::vector<Eigen::Vector3f>& target, const Eigen::Matrix4d& T_init,
                        const AlignOptions& options) {
  if (source.size() < 6 || target.size() < 6) {
    AlignResult r;
    r.T_target_source = T_init;
    return r;
  }
  return align_rigid(source, RigidTarget(target, options.normal_neighbors), T_init, options);
}

AlignResult align_rigid(const std::vector<Eigen::Vector3f>& source, const RigidTarget& prepared,
                        const Eigen::Matrix4d& T_init, const AlignOptions& options) {
  AlignResult r;
  r.T_target_source = T_init;
  const std::vector<Eigen::Vector3f>& target = prepared.points();
  if (source.size() < 6 || target.size() < 6) return r;
  const std::size_t stride =
      std::max<std::size_t>(1, source.size() / std::max<std::size_t>(1, options.max_source_points));
  std::vector<Eigen::Vector3d> src;
  for (std::size_t i = 0; i < source.size(); i += stride) src.push_back(source[i].cast<double>());
  const NearestNeighbors& nn = prepared.tree();
  const std::vector<Eigen::Vector3d>& normals = prepared.normals();
  const auto n = static_cast<long>(src.size());
  std::vector<double> dist(src.size());
  std::vector<std::size_t> match(src.size());
  std::vector<Eigen::Vector3d> moved(src.size());

  for (int it = 1; it <= options.max_iterations; ++it) {
    r.iterations = it;
    const Eigen::Matrix3d R = r.T_target_source.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = r.T_target_source.topRightCorner<3, 1>();
#pragma omp parallel for schedule(static, 256)
    for (long i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      moved[k] = R * src[k] + t;
      float sq = 0.0f;
      match[k] = nn.nearest(moved[k].cast<float>(), sq);
      dist[k] = (moved[k] - target[match[k]].cast<double>()).norm();
    }
    r.median_mm = median(dist);
    const double cutoff = options.trim_factor * r.median_mm;
    Eigen::Matrix<double, 6, 6> A = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> b = Eigen::Matrix<double, 6, 1>::Zero();
    double sq_sum = 0.0;
    std::size_t kept = 0;
    for (std::size_t k = 0; k < src.size(); ++k) {
      const Eigen::Vector3d& nrm = normals[match[k]];
      if (dist[k] > cutoff || nrm.isZero()) continue;
      const Eigen::Vector3d q = target[match[k]].cast<double>();
      Eigen::Matrix<double, 6, 1> J;
      J << moved[k].cross(nrm), nrm;
      const double res = nrm.dot(moved[k] - q);
      A += J * J.transpose();
      b -= J * res;
      sq_sum += dist[k] * dist[k];
      ++kept;
    }
    r.inliers = kept;
    r.inlier_rms_mm = kept > 0 ? std::sqrt(sq_sum / static_cast<double>(kept)) : 0.0;
    if (kept < 6) break;
    const Eigen::Matrix<double, 6, 1> x = A.ldlt().solve(b);
    if (!x.allFinite()) break;
    Eigen::Matrix4d step = Eigen::Matrix4d::Identity();
    const Eigen::Vector3d w = x.head<3>();
    if (w.norm() > 0)
      step.topLeftCorner<3, 3>() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
    step.topRightCorner<3, 1>() = x.tail<3>();
    r.T_target_source = step * r.T_target_source;
    // Largest displacement of any source point by this step (bounded via the farthest point).
    double moved_max = 0.0;
    for (std::size_t k = 0; k < src.size(); k += std::max<std::size_t>(1, src.size() / 1000)) {
      moved_max = std::max(
          moved_max,
          ((step.topLeftCorner<3, 3>() * moved[k] + step.topRightCorner<3, 1>()) - moved[k])
              .norm());
    }
    if (moved_max < options.min_step_mm) {
      r.converged = true;
      break;
    }
  }
  return r;
}

namespace {

// The centroid and the principal axes (columns, by decreasing variance, right-handed) of points.
std::pair<Eigen::Vector3d, Eigen::Matrix3d> principal_axes(const std::vector<Eigen::Vector3f>& p) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& q : p) mean += q.cast<double>();
  mean /= static_cast<double>(std::max<std::size_t>(1, p.size()));
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& q : p) {
    const Eigen::Vector3d d = q.cast<double>() - mean;
    C += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  Eigen::Matrix3d axes;
  axes.col(0) = eig.eigenvectors().col(2);
  axes.col(1) = eig.eigenvectors().col(1);
  axes.col(2) = axes.col(0).cross(axes.col(1));
  return {mean, axes};
}

}  // namespace

AlignResult align_by_principal_axes(const std::vector<Eigen::Vector3f>& source,
                                    const RigidTarget& target, const AlignOptions& fine,
                                    const CoarseOptions& coarse) {
  if (source.size() < 6 || target.points().size() < 6) return AlignResult{};
  const auto [c_src, A_src] = principal_axes(source);
  const auto [c_tgt, A_tgt] = principal_axes(target.points());
  // Every candidate start, screened by the median distance of a few source points there.
  std::vector<Eigen::Vector3f> probe;
  const std::size_t probe_stride = std::max<std::size_t>(1, source.size() / 500);
  for (std::size_t i = 0; i < source.size(); i += probe_stride) probe.push_back(source[i]);
  std::vector<std::pair<double, Eigen::Matrix4d>> starts;
  const int steps = std::max(1, coarse.yaw_steps);
  for (const double flip : {0.0, M_PI}) {
    for (int k = 0; k < steps; ++k) {
      // Source axes onto target axes, then a turn about the target's longest axis (and, for the
      // other way up, a half turn about its second).
      const Eigen::Matrix3d turn =
          Eigen::AngleAxisd(2.0 * M_PI * k / steps, A_tgt.col(0)).toRotationMatrix() *
          Eigen::AngleAxisd(flip, A_tgt.col(1)).toRotationMatrix();
      Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
      T.topLeftCorner<3, 3>() = turn * A_tgt * A_src.transpose();
      T.topRightCorner<3, 1>() = c_tgt - T.topLeftCorner<3, 3>() * c_src;
      std::vector<double> d(probe.size());
      for (std::size_t i = 0; i < probe.size(); ++i) {
        float sq = 0.0f;
        const Eigen::Vector3f q =
            (T * probe[i].cast<double>().homogeneous()).head<3>().cast<float>();
        target.tree().nearest(q, sq);
        d[i] = std::sqrt(static_cast<double>(sq));
      }
      starts.emplace_back(median(d), T);
    }
  }
  std::sort(starts.begin(), starts.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  // The most promising ones refined by a short ICP each; the best of those by the full one.
  AlignOptions trial = fine;
  trial.max_iterations = coarse.trial_iterations;
  trial.max_source_points = coarse.trial_points;
  AlignResult best;
  bool have = false;
  const std::size_t n = std::min<std::size_t>(starts.size(), std::max(1, coarse.refined_starts));
  for (std::size_t k = 0; k < n; ++k) {
    const AlignResult r = align_rigid(source, target, starts[k].second, trial);
    if (r.inliers >= 6 && (!have || r.median_mm < best.median_mm)) {
      best = r;
      have = true;
    }
  }
  if (!have) return AlignResult{};
  return align_rigid(source, target, best.T_target_source, fine);
}

}  // namespace tb::eval
