#include "eval/rigid_align.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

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

AlignResult align_rigid(const std::vector<Eigen::Vector3f>& source,
                        const std::vector<Eigen::Vector3f>& target, const Eigen::Matrix4d& T_init,
                        const AlignOptions& options) {
  AlignResult r;
  r.T_target_source = T_init;
  if (source.size() < 6 || target.size() < 6) return r;
  const std::size_t stride =
      std::max<std::size_t>(1, source.size() / std::max<std::size_t>(1, options.max_source_points));
  std::vector<Eigen::Vector3d> src;
  for (std::size_t i = 0; i < source.size(); i += stride) src.push_back(source[i].cast<double>());
  const NearestNeighbors nn(target);
  const std::vector<Eigen::Vector3d> normals = pca_normals(target, nn, options.normal_neighbors);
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
    const double cutoff = options.trim_factor * median(dist);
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

}  // namespace tb::eval
