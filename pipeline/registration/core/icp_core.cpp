#include "pipeline/registration/core/icp_core.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "eval/nearest.hpp"
#include "eval/summary.hpp"
#include "pipeline/registration/core/local_geometry.hpp"
#include "pipeline/registration/stop_rule.hpp"

namespace tb::reg::core {
namespace {

using detail::grid_normals_on;
using detail::grid_pca_into;
using detail::grid_pca_normals_on;
using detail::normals_of;
using detail::pixel_map;
using detail::ProjectiveMatcher;

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d m;
  m << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return m;
}

// exp of the twist (w, v) as a left update: p -> R(w) p + v.
Eigen::Matrix4d twist(const Vec6& x) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const Eigen::Vector3d w = x.head<3>();
  const double a = w.norm();
  if (a > 0.0) T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(a, w / a).toRotationMatrix();
  T.topRightCorner<3, 1>() = x.tail<3>();
  return T;
}

struct Pair {
  std::size_t source = 0, target = 0;
  double distance = 0.0;
};

// The normal equations of one iteration at its pairs, and the mean robust cost there.
struct System {
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  double cost = 0.0;
};

}  // namespace

RegistrationResult align(const ChainSpec& spec, const ChainParams& p,
                         const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                         const Eigen::Matrix4d& T_init) {
  RegistrationResult r;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  r.T_target_source = T_init;
  if (source.size() < 6 || target.size() < 6) {
    r.status = "failed";
    r.reason = "failed";
    r.message = std::string("fewer than 6 points in the ") +
                (source.size() < 6 ? "source" : "target") + " cloud";
    return r;
  }
  const bool planes = spec.residual != Residual::PointToPoint;
  const bool gicp = spec.residual == Residual::PlaneToPlane;
  const bool projective = spec.association == Association::Projective;
  if (projective && !target.has_grid()) {
    r.status = "failed";
    r.reason = "failed";
    r.message =
        "projective association needs the target's depth grid (a cloud back-projected from a "
        "depth frame and not moved since)";
    return r;
  }
  if (p.plane_at_centroid &&
      (spec.residual != Residual::PointToPlane || (projective && p.grid_normal_radius_px <= 0))) {
    r.status = "failed";
    r.reason = "failed";
    r.message =
        "plane_at_centroid needs the point_to_plane residual and PCA normals (a k-d tree "
        "association, or grid_normal_radius_px > 0)";
    return r;
  }
  // The sampled source, and what each part needs of both clouds: the source's normals at its
  // sampled points (from all its points), the target's where a pair needs them, each once.
  std::vector<std::size_t> sampled;
  for (std::size_t i = 0; i < source.points.size();
       i += static_cast<std::size_t>(std::max(1, p.source_stride)))
    sampled.push_back(i);
  std::vector<Eigen::Vector3f> src;
  src.reserve(sampled.size());
  for (const std::size_t i : sampled) src.push_back(source.points[i]);
  const bool need_src_normals =
      spec.residual == Residual::Symmetric || gicp || p.normal_max_angle_deg > 0.0;
  const bool need_tgt_normals = planes || p.normal_max_angle_deg > 0.0;
  std::vector<Eigen::Matrix3d> cov_src, cov_tgt;
  std::vector<Eigen::Vector3d> n_src, n_tgt;
  if (need_src_normals) {
    std::vector<Eigen::Vector3d> all_n(source.points.size());
    std::vector<Eigen::Matrix3d> all_c(gicp ? source.points.size() : 0);
    if (p.grid_normal_radius_px > 0 && source.has_grid()) {
      all_n = grid_pca_normals_on(source, pixel_map(source), p.grid_normal_radius_px,
                                  gicp ? &all_c : nullptr, p.covariance_epsilon, &sampled);
    } else if (projective && source.has_grid()) {
      all_n = grid_normals(source, gicp ? &all_c : nullptr, p.covariance_epsilon);
    } else {
      const eval::NearestNeighbors source_tree(source.points);
      normals_of(source_tree, source.points, sampled, p.normal_k, p.covariance_epsilon, all_n,
                 gicp ? &all_c : nullptr);
    }
    for (const std::size_t i : sampled) {
      n_src.push_back(all_n[i]);
      if (gicp) cov_src.push_back(all_c[i]);
    }
  }
  // plane_at_centroid, the source's side: each sampled point moves along its normal onto the plane
  // fitted through its neighbourhood (the grid window's, or its normal_k nearest neighbours').
  if (p.plane_at_centroid) {
    std::vector<Eigen::Vector3d> nn(source.points.size(), Eigen::Vector3d::Zero());
    std::vector<double> off(source.points.size(), 0.0);
    if (p.grid_normal_radius_px > 0 && source.has_grid()) {
      grid_pca_into(source, pixel_map(source), p.grid_normal_radius_px, p.covariance_epsilon,
                    &sampled, nn, nullptr, &off);
    } else {
      const eval::NearestNeighbors source_tree(source.points);
      normals_of(source_tree, source.points, sampled, p.normal_k, p.covariance_epsilon, nn, nullptr,
                 &off);
    }
    for (std::size_t k = 0; k < sampled.size(); ++k) {
      const std::size_t i = sampled[k];
      src[k] = (source.points[i].cast<double>() + off[i] * nn[i]).cast<float>();
    }
  }
  // The target's search: a k-d tree built once, or its grid; with the grid every normal comes
  // from its pixel neighbours at once, cheaper than a kNN query for the few pairs that need one.
  std::optional<eval::NearestNeighbors> tree;
  std::optional<ProjectiveMatcher> matcher;
  std::vector<char> tgt_done;
  // With grid_normal_radius_px the target's normals come from its grid window, else from its
  // grid's stencil (projective) or its kNN (k-d tree); the window's and the kNN's lazily, for the
  // target points a pair needs, each once.
  const bool grid_pca = p.grid_normal_radius_px > 0 && target.has_grid();
  std::vector<std::int32_t> target_map;
  if (projective) {
    matcher.emplace(target, p.projective_window_px);
    if (need_tgt_normals && !grid_pca)
      n_tgt =
          grid_normals_on(target, matcher->map(), gicp ? &cov_tgt : nullptr, p.covariance_epsilon);
    if (p.kd_tree_iterations > 0) tree.emplace(target.points);  // the first iterations' pairs
  } else {
    tree.emplace(target.points);
    if (grid_pca && need_tgt_normals) target_map = pixel_map(target);
  }
  const bool lazy_tgt = need_tgt_normals && (grid_pca || !projective);
  if (lazy_tgt) {
    n_tgt.assign(target.points.size(), Eigen::Vector3d::Zero());
    if (gicp) cov_tgt.assign(target.points.size(), Eigen::Matrix3d::Identity());
    tgt_done.assign(target.points.size(), 0);
  }
  // plane_at_centroid, the target's side: each target point's offset to the plane fitted through
  // its neighbourhood, which the point-to-plane residual is measured to.
  const bool anchor = p.plane_at_centroid;
  std::vector<double> off_tgt(anchor ? target.points.size() : 0, 0.0);
  const std::vector<std::int32_t>& grid_map = matcher ? matcher->map() : target_map;
  std::vector<std::size_t> wanted;
  // The correspondence limit of iteration i: max_correspondence_mm, or, with a start, the start
  // shrunk by `correspondence_decay` each iteration down to it (a start far off the solution
  // still finds pairs; near it the limit is the chosen one).
  const auto limit_mm = [&p](int i) {
    if (!(p.max_correspondence_start_mm > p.max_correspondence_mm)) return p.max_correspondence_mm;
    return std::max(p.max_correspondence_mm,
                    p.max_correspondence_start_mm * std::pow(p.correspondence_decay, i));
  };
  double max_d2 = 0.0;
  float search_d2 = 0.0f;
  const double cos_max = std::cos(p.normal_max_angle_deg * M_PI / 180.0);

  Eigen::Matrix4d T = T_init;
  std::vector<double> costs;
  std::vector<Eigen::Vector3d> moved(src.size()), moved_n(n_src.size());
  std::vector<Eigen::Vector3f> moved_f(src.size());
  std::vector<Pair> pairs;
  std::vector<long> match(src.size());
  std::vector<float> match_d2(src.size());
  // Each sampled source point's partner (-1: none) this iteration and the one before.
  std::vector<long> partner(src.size(), -1), partner_before;
  // Each pair's residual norm, residual, Jacobian and weight matrix: reused by every iteration.
  std::vector<double> norms;
  std::vector<Eigen::Vector3d> res_all;
  std::vector<Eigen::Matrix<double, 3, 6>> J_all;
  std::vector<Eigen::Matrix3d> M_all;
  double lambda = -1.0;  // Levenberg-Marquardt damping, set at the first step
  r.reason = "iterations";
  int it = 0;
  for (; it < p.max_iterations; ++it) {
    if (elapsed_s() > p.time_cap_s) {
      r.reason = "time_cap";
      break;
    }
    const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
    const Eigen::Vector3d t = T.topRightCorner<3, 1>();
    const auto n = static_cast<long>(src.size());
    const double limit = limit_mm(it);
    max_d2 = limit * limit;
    // A hair above the limit, so that a pair at exactly the limit is still found and kept.
    search_d2 = std::nextafter(static_cast<float>(max_d2), INFINITY);
    // Projective runs may start on the k-d tree: its pairs reach beyond the window while the
    // source is still far off.
    const bool by_tree = !matcher || it < p.kd_tree_iterations;
    const bool warm = by_tree && it > 0;  // the previous iteration's pairs came from the tree
#pragma omp parallel for schedule(static, 512)
    for (long i = 0; i < n; ++i) {
      const auto k = static_cast<std::size_t>(i);
      moved[k] = R * src[k].cast<double>() + t;
      moved_f[k] = moved[k].cast<float>();
      if (!n_src.empty()) moved_n[k] = R * n_src[k];
      float d2 = 0.0f;
      if (by_tree) {
        // Bounded by the correspondence limit: a point beyond it is no pair either way. After the
        // first iteration, also by the distance to the previous pair's target point (a hair
        // above it, for the rounding): the nearest point is no farther, and the bound only prunes
        // branches that hold no point within it, so the same point is found, faster.
        float bound = search_d2;
        if (warm && match_d2[k] <= max_d2) {
          const Eigen::Vector3f& q = target.points[static_cast<std::size_t>(match[k])];
          const float dx = moved_f[k].x() - q.x(), dy = moved_f[k].y() - q.y(),
                      dz = moved_f[k].z() - q.z();
          bound = std::min(bound, (dx * dx + dy * dy + dz * dz) * (1.0f + 1e-5f) + 1e-12f);
        }
        const std::size_t j = tree->nearest_within(moved_f[k], bound, d2);
        match[k] = j == eval::NearestNeighbors::npos ? 0 : static_cast<long>(j);
        if (j == eval::NearestNeighbors::npos) d2 = std::numeric_limits<float>::infinity();
      } else {
        match[k] = matcher->nearest(moved_f[k], d2);
      }
      match_d2[k] = d2;
    }
    if (lazy_tgt) {
      wanted.clear();
      for (std::size_t k = 0; k < src.size(); ++k) {
        const auto j = static_cast<std::size_t>(match[k]);
        if (match_d2[k] <= max_d2 && !tgt_done[j]) {
          tgt_done[j] = 1;
          wanted.push_back(j);
        }
      }
      if (grid_pca)
        grid_pca_into(target, grid_map, p.grid_normal_radius_px, p.covariance_epsilon, &wanted,
                      n_tgt, gicp ? &cov_tgt : nullptr, anchor ? &off_tgt : nullptr);
      else
        normals_of(*tree, target.points, wanted, p.normal_k, p.covariance_epsilon, n_tgt,
                   gicp ? &cov_tgt : nullptr, anchor ? &off_tgt : nullptr);
    }
    // Rejectors: distance, normals, mutual, trimming.
    pairs.clear();
    std::optional<eval::NearestNeighbors> back;
    if (spec.mutual) back.emplace(moved_f);
    for (std::size_t k = 0; k < src.size(); ++k) {
      if (!(match_d2[k] <= max_d2)) continue;
      const auto j = static_cast<std::size_t>(match[k]);
      // A grid normal needs pixel neighbours: a lone target pixel has none to pair along.
      if ((projective || grid_pca) && planes && n_tgt[j].squaredNorm() == 0.0) continue;
      if (p.normal_max_angle_deg > 0.0 && !n_src.empty() && moved_n[k].dot(n_tgt[j]) < cos_max)
        continue;
      if (back) {
        float d2 = 0.0f;
        if (back->nearest(target.points[j], d2) != k) continue;
      }
      pairs.push_back({k, j, std::sqrt(static_cast<double>(match_d2[k]))});
    }
    if (p.trim_fraction < 1.0 && !pairs.empty()) {
      const auto keep = std::max<std::size_t>(
          6, static_cast<std::size_t>(std::ceil(p.trim_fraction * pairs.size())));
      if (keep < pairs.size()) {
        std::nth_element(pairs.begin(), pairs.begin() + static_cast<long>(keep), pairs.end(),
                         [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
        pairs.resize(keep);
      }
    }
    if (pairs.size() < 6) {
      // Too few pairs to estimate a motion: the run has no result, whatever T is by now.
      r.status = "failed";
      r.reason = "no_correspondences";
      r.message = fmt::format(
          "{} pairs within the correspondence limit of {:g} mm (and the other rejectors) at "
          "iteration {}: at least 6 are needed",
          pairs.size(), limit_mm(it), it + 1);
      break;
    }
    // How much of the pair set changed since the last iteration: costs of different pair sets
    // are not comparable, so the cost stop watches only a run of stable ones.
    bool pairs_stable = !(p.cost_max_pairs_changed < 1.0);  // 1: every iteration counts
    if (!pairs_stable) {
      partner_before.swap(partner);
      partner.assign(src.size(), -1);
      for (const Pair& q : pairs) partner[q.source] = static_cast<long>(q.target);
    }
    if (!pairs_stable && it > 0) {
      std::size_t changed = 0, either = 0;
      for (std::size_t k = 0; k < src.size(); ++k) {
        if (partner[k] < 0 && partner_before[k] < 0) continue;
        ++either;
        changed += partner[k] != partner_before[k] ? 1 : 0;
      }
      pairs_stable = either > 0 && static_cast<double>(changed) <=
                                       p.cost_max_pairs_changed * static_cast<double>(either);
    }
    // Residuals (scalar for the plane residuals, 3-vectors otherwise) and their Jacobians at
    // the source point `a` moved by (R, t), with the pair's information matrix M for
    // plane-to-plane.
    const bool scalar =
        spec.residual == Residual::PointToPlane || spec.residual == Residual::Symmetric;
    const auto residual_of = [&](const Pair& q, const Eigen::Matrix3d& Rc, const Eigen::Vector3d& a,
                                 Eigen::Vector3d& res, Eigen::Matrix<double, 3, 6>* J,
                                 Eigen::Matrix3d& M) {
      const Eigen::Vector3d b = target.points[q.target].cast<double>();
      if (scalar) {
        Eigen::Vector3d nrm = n_tgt[q.target];
        if (spec.residual == Residual::Symmetric) {
          const Eigen::Vector3d sum = Rc * n_src[q.source] + nrm;
          if (sum.squaredNorm() > 1e-12) nrm = sum.normalized();
        }
        res = Eigen::Vector3d(nrm.dot(a - b) - (anchor ? off_tgt[q.target] : 0.0), 0, 0);
        if (J) {
          J->setZero();
          J->block<1, 3>(0, 0) = a.cross(nrm).transpose();
          J->block<1, 3>(0, 3) = nrm.transpose();
        }
        M.setIdentity();
        return std::abs(res.x());
      }
      res = a - b;
      if (J) {
        J->block<3, 3>(0, 0) = -skew(a);
        J->block<3, 3>(0, 3).setIdentity();
      }
      if (gicp) {
        M = (cov_tgt[q.target] + Rc * cov_src[q.source] * Rc.transpose() +
             1e-9 * Eigen::Matrix3d::Identity())
                .inverse();
      } else {
        M.setIdentity();
      }
      return std::sqrt(res.dot(M * res));
    };
    // The scale of the kernel: fixed, or from the MAD of this iteration's residual norms.
    double scale = p.kernel_scale_mm;
    // Each pair's residual, Jacobian and weight matrix, once: the kernel's scale needs all the
    // norms before any pair can be weighed.
    norms.resize(pairs.size());
    res_all.resize(pairs.size());
    J_all.resize(pairs.size());
    M_all.resize(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i) {
      norms[i] = residual_of(pairs[i], R, moved[pairs[i].source], res_all[i], &J_all[i], M_all[i]);
    }
    if (spec.kernel != Kernel::None && !(scale > 0.0)) {
      scale = kernel_constant(spec.kernel) * 1.4826 * eval::median(norms);
      if (!(scale > 1e-9)) scale = 1e-9;
    }
    const auto rho = [&](double d) {
      return spec.kernel == Kernel::None ? 0.5 * d * d
                                         : scale * scale * kernel_cost(spec.kernel, d / scale);
    };
    System sys;
    {
      for (std::size_t i = 0; i < pairs.size(); ++i) {
        const Eigen::Vector3d& res = res_all[i];
        const Eigen::Matrix<double, 3, 6>& J = J_all[i];
        const Eigen::Matrix3d& M = M_all[i];
        sys.cost += rho(norms[i]);
        const double w =
            spec.kernel == Kernel::None ? 1.0 : kernel_weight(spec.kernel, norms[i] / scale);
        if (w == 0.0) continue;
        if (scalar) {
          const Vec6 j = J.row(0).transpose();
          sys.H += w * j * j.transpose();
          sys.g += w * j * res.x();
        } else {
          sys.H += w * J.transpose() * M * J;
          sys.g += w * J.transpose() * M * res;
        }
      }
      sys.cost /= static_cast<double>(pairs.size());
    }
    // The robust cost of this iteration's pairs under another transform.
    const auto cost_at = [&](const Eigen::Matrix4d& Tc) {
      const Eigen::Matrix3d Rc = Tc.topLeftCorner<3, 3>();
      const Eigen::Vector3d tc = Tc.topRightCorner<3, 1>();
      Eigen::Vector3d res;
      Eigen::Matrix3d M;
      double c = 0.0;
      for (const Pair& q : pairs)
        c += rho(residual_of(q, Rc, Rc * src[q.source].cast<double>() + tc, res, nullptr, M));
      return c / static_cast<double>(pairs.size());
    };
    Vec6 step;
    if (spec.solver == Solver::GaussNewton) {
      step = sys.H.ldlt().solve(-sys.g);
    } else {
      // Levenberg-Marquardt: damp until the step lowers the cost of these pairs.
      if (lambda < 0.0) lambda = 1e-4;
      step.setZero();
      for (int attempt = 0; attempt < 10; ++attempt) {
        Mat6 A = sys.H;
        A.diagonal() *= 1.0 + lambda;
        const Vec6 trial = A.ldlt().solve(-sys.g);
        if (trial.allFinite() && cost_at(twist(trial) * T) < sys.cost) {
          step = trial;
          lambda = std::max(lambda / 3.0, 1e-9);
          break;
        }
        lambda *= 4.0;
      }
    }
    // A trust region on the turn: a linearised step from far off can overshoot so far that the
    // next iteration finds no pairs; the step keeps its direction and is shortened.
    if (p.max_step_rotation_deg > 0.0 && step.allFinite()) {
      const double turn = step.head<3>().norm() * 180.0 / M_PI;
      if (turn > p.max_step_rotation_deg) step *= p.max_step_rotation_deg / turn;
    }
    if (!step.allFinite()) {
      r.status = "failed";
      r.reason = "failed";
      r.message = "the linear system of an iteration is singular";
      break;
    }
    T = twist(step) * T;
    if (!pairs_stable) costs.clear();
    costs.push_back(sys.cost);
    const double turn_deg = step.head<3>().norm() * 180.0 / M_PI;
    if (step.tail<3>().norm() < p.step_translation_mm && turn_deg < p.step_rotation_deg) {
      r.reason = "transform";
      ++it;
      break;
    }
    if (cost_stalled(costs, p.cost_window, p.cost_relative_change)) {
      r.reason = "cost";
      ++it;
      break;
    }
  }
  r.iterations = it;
  if (r.ok()) {
    r.T_target_source = T;
    r.converged = r.reason == "transform" || r.reason == "cost";
    r.iteration_cap_hit = r.reason == "iterations";
    r.identity_flag = T == T_init;
  }
  r.time_ms = elapsed_s() * 1000.0;
  return r;
}

}  // namespace tb::reg::core
