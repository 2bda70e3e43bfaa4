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

// One registration's run, its parts as member functions in the order an iteration calls them:
// associate (each sampled source point's nearest target point, on the k-d tree or the target's
// grid), reject (distance, grid normal, normal angle, mutual, trimming), linearize (residuals,
// Jacobians, the kernel's weights, the normal equations), solve (Gauss-Newton or damped
// Levenberg-Marquardt, the trust region on the turn) and the stop tests. docs/registration_core.md.
class Aligner {
 public:
  Aligner(const ChainSpec& spec, const ChainParams& p, const cloud::ViewCloud& source,
          const cloud::ViewCloud& target)
      : spec_(spec),
        p_(p),
        source_(source),
        target_(target),
        planes_(spec.residual != Residual::PointToPoint),
        gicp_(spec.residual == Residual::PlaneToPlane),
        projective_(spec.association == Association::Projective),
        scalar_(spec.residual == Residual::PointToPlane || spec.residual == Residual::Symmetric),
        grid_pca_(p.grid_normal_radius_px > 0 && target.has_grid()),
        anchor_(p.plane_at_centroid),
        cos_max_(std::cos(p.normal_max_angle_deg * M_PI / 180.0)) {}

  RegistrationResult run(const Eigen::Matrix4d& T_init);

 private:
  std::string refusal() const;
  void prepare_source();
  void prepare_target();
  double limit_mm(int i) const;
  void associate(int it, const Eigen::Matrix4d& T);
  void reject();
  bool pairs_stable(int it);
  double residual_of(const Pair& q, const Eigen::Matrix3d& Rc, const Eigen::Vector3d& a,
                     Eigen::Vector3d& res, Eigen::Matrix<double, 3, 6>* J,
                     Eigen::Matrix3d& M) const;
  double rho(double d) const;
  System linearize(const Eigen::Matrix3d& R);
  double cost_at(const Eigen::Matrix4d& Tc) const;
  Vec6 solve(const System& sys, const Eigen::Matrix4d& T);
  const std::vector<std::int32_t>& grid_map() const {
    return matcher_ ? matcher_->map() : target_map_;
  }

  const ChainSpec& spec_;
  const ChainParams& p_;
  const cloud::ViewCloud& source_;
  const cloud::ViewCloud& target_;
  const bool planes_, gicp_, projective_, scalar_, grid_pca_, anchor_;
  const double cos_max_;
  bool lazy_tgt_ = false;
  // The sampled source (and its normals and covariances) and the target's per-point parts.
  std::vector<std::size_t> sampled_;
  std::vector<Eigen::Vector3f> src_;
  std::vector<Eigen::Matrix3d> cov_src_, cov_tgt_;
  std::vector<Eigen::Vector3d> n_src_, n_tgt_;
  std::vector<double> off_tgt_;
  // The target's search: a k-d tree built once, or its grid.
  std::optional<eval::NearestNeighbors> tree_;
  std::optional<ProjectiveMatcher> matcher_;
  std::vector<char> tgt_done_;
  std::vector<std::int32_t> target_map_;
  std::vector<std::size_t> wanted_;
  // Per iteration: the moved source, each point's match, the pairs, and each sampled source
  // point's partner (-1: none) this iteration and the one before.
  double max_d2_ = 0.0;
  float search_d2_ = 0.0f;
  std::vector<Eigen::Vector3d> moved_, moved_n_;
  std::vector<Eigen::Vector3f> moved_f_;
  std::vector<Pair> pairs_;
  std::vector<long> match_;
  std::vector<float> match_d2_;
  std::vector<long> partner_, partner_before_;
  // Each pair's residual norm, residual, Jacobian and weight matrix: reused by every iteration.
  std::vector<double> norms_;
  std::vector<Eigen::Vector3d> res_all_;
  std::vector<Eigen::Matrix<double, 3, 6>> J_all_;
  std::vector<Eigen::Matrix3d> M_all_;
  double scale_ = 0.0;    // the kernel's scale this iteration
  double lambda_ = -1.0;  // Levenberg-Marquardt damping, set at the first step
};

std::string Aligner::refusal() const {
  if (source_.size() < 6 || target_.size() < 6)
    return std::string("fewer than 6 points in the ") + (source_.size() < 6 ? "source" : "target") +
           " cloud";
  if (projective_ && !target_.has_grid())
    return "projective association needs the target's depth grid (a cloud back-projected from a "
           "depth frame and not moved since)";
  if (p_.plane_at_centroid &&
      (spec_.residual != Residual::PointToPlane || (projective_ && p_.grid_normal_radius_px <= 0)))
    return "plane_at_centroid needs the point_to_plane residual and PCA normals (a k-d tree "
           "association, or grid_normal_radius_px > 0)";
  return {};
}

// The sampled source, and what each part needs of it: its normals at its sampled points (from
// all its points), each once.
void Aligner::prepare_source() {
  for (std::size_t i = 0; i < source_.points.size();
       i += static_cast<std::size_t>(std::max(1, p_.source_stride)))
    sampled_.push_back(i);
  src_.reserve(sampled_.size());
  for (const std::size_t i : sampled_) src_.push_back(source_.points[i]);
  const bool need_src_normals =
      spec_.residual == Residual::Symmetric || gicp_ || p_.normal_max_angle_deg > 0.0;
  if (need_src_normals) {
    std::vector<Eigen::Vector3d> all_n(source_.points.size());
    std::vector<Eigen::Matrix3d> all_c(gicp_ ? source_.points.size() : 0);
    if (p_.grid_normal_radius_px > 0 && source_.has_grid()) {
      all_n = grid_pca_normals_on(source_, pixel_map(source_), p_.grid_normal_radius_px,
                                  gicp_ ? &all_c : nullptr, p_.covariance_epsilon, &sampled_);
    } else if (projective_ && source_.has_grid()) {
      all_n = grid_normals(source_, gicp_ ? &all_c : nullptr, p_.covariance_epsilon);
    } else {
      const eval::NearestNeighbors source_tree(source_.points);
      normals_of(source_tree, source_.points, sampled_, p_.normal_k, p_.covariance_epsilon, all_n,
                 gicp_ ? &all_c : nullptr);
    }
    for (const std::size_t i : sampled_) {
      n_src_.push_back(all_n[i]);
      if (gicp_) cov_src_.push_back(all_c[i]);
    }
  }
  // plane_at_centroid, the source's side: each sampled point moves along its normal onto the plane
  // fitted through its neighbourhood (the grid window's, or its normal_k nearest neighbours').
  if (p_.plane_at_centroid) {
    std::vector<Eigen::Vector3d> nn(source_.points.size(), Eigen::Vector3d::Zero());
    std::vector<double> off(source_.points.size(), 0.0);
    if (p_.grid_normal_radius_px > 0 && source_.has_grid()) {
      grid_pca_into(source_, pixel_map(source_), p_.grid_normal_radius_px, p_.covariance_epsilon,
                    &sampled_, nn, nullptr, &off);
    } else {
      const eval::NearestNeighbors source_tree(source_.points);
      normals_of(source_tree, source_.points, sampled_, p_.normal_k, p_.covariance_epsilon, nn,
                 nullptr, &off);
    }
    for (std::size_t k = 0; k < sampled_.size(); ++k) {
      const std::size_t i = sampled_[k];
      src_[k] = (source_.points[i].cast<double>() + off[i] * nn[i]).cast<float>();
    }
  }
}

// The target's search: a k-d tree built once, or its grid; with the grid every normal comes from
// its pixel neighbours at once, cheaper than a kNN query for the few pairs that need one. With
// grid_normal_radius_px the target's normals come from its grid window, else from its grid's
// stencil (projective) or its kNN (k-d tree); the window's and the kNN's lazily, for the target
// points a pair needs, each once.
void Aligner::prepare_target() {
  const bool need_tgt_normals = planes_ || p_.normal_max_angle_deg > 0.0;
  if (projective_) {
    matcher_.emplace(target_, p_.projective_window_px);
    if (need_tgt_normals && !grid_pca_)
      n_tgt_ = grid_normals_on(target_, matcher_->map(), gicp_ ? &cov_tgt_ : nullptr,
                               p_.covariance_epsilon);
    if (p_.kd_tree_iterations > 0) tree_.emplace(target_.points);  // the first iterations' pairs
  } else {
    tree_.emplace(target_.points);
    if (grid_pca_ && need_tgt_normals) target_map_ = pixel_map(target_);
  }
  lazy_tgt_ = need_tgt_normals && (grid_pca_ || !projective_);
  if (lazy_tgt_) {
    n_tgt_.assign(target_.points.size(), Eigen::Vector3d::Zero());
    if (gicp_) cov_tgt_.assign(target_.points.size(), Eigen::Matrix3d::Identity());
    tgt_done_.assign(target_.points.size(), 0);
  }
  // plane_at_centroid, the target's side: each target point's offset to the plane fitted
  // through its neighbourhood, which the point-to-plane residual is measured to.
  off_tgt_.assign(anchor_ ? target_.points.size() : 0, 0.0);
}

// The correspondence limit of iteration i: max_correspondence_mm, or, with a start, the start
// shrunk by `correspondence_decay` each iteration down to it (a start far off the solution still
// finds pairs; near it the limit is the chosen one).
double Aligner::limit_mm(int i) const {
  if (!(p_.max_correspondence_start_mm > p_.max_correspondence_mm)) return p_.max_correspondence_mm;
  return std::max(p_.max_correspondence_mm,
                  p_.max_correspondence_start_mm * std::pow(p_.correspondence_decay, i));
}

// Each sampled source point moved by T and matched, and the target's lazy normals of the matched
// points computed.
void Aligner::associate(int it, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  const auto n = static_cast<long>(src_.size());
  const double limit = limit_mm(it);
  max_d2_ = limit * limit;
  // A hair above the limit, so that a pair at exactly the limit is still found and kept.
  search_d2_ = std::nextafter(static_cast<float>(max_d2_), INFINITY);
  // Projective runs may start on the k-d tree: its pairs reach beyond the window while the
  // source is still far off.
  const bool by_tree = !matcher_ || it < p_.kd_tree_iterations;
  const bool warm = by_tree && it > 0;  // the previous iteration's pairs came from the tree
#pragma omp parallel for schedule(static, 512)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    moved_[k] = R * src_[k].cast<double>() + t;
    moved_f_[k] = moved_[k].cast<float>();
    if (!n_src_.empty()) moved_n_[k] = R * n_src_[k];
    float d2 = 0.0f;
    if (by_tree) {
      // Bounded by the correspondence limit: a point beyond it is no pair either way. After the
      // first iteration, also by the distance to the previous pair's target point (a hair
      // above it, for the rounding): the nearest point is no farther, and the bound only prunes
      // branches that hold no point within it, so the same point is found, faster.
      float bound = search_d2_;
      if (warm && match_d2_[k] <= max_d2_) {
        const Eigen::Vector3f& q = target_.points[static_cast<std::size_t>(match_[k])];
        const float dx = moved_f_[k].x() - q.x(), dy = moved_f_[k].y() - q.y(),
                    dz = moved_f_[k].z() - q.z();
        bound = std::min(bound, (dx * dx + dy * dy + dz * dz) * (1.0f + 1e-5f) + 1e-12f);
      }
      const std::size_t j = tree_->nearest_within(moved_f_[k], bound, d2);
      match_[k] = j == eval::NearestNeighbors::npos ? 0 : static_cast<long>(j);
      if (j == eval::NearestNeighbors::npos) d2 = std::numeric_limits<float>::infinity();
    } else {
      match_[k] = matcher_->nearest(moved_f_[k], d2);
    }
    match_d2_[k] = d2;
  }
  if (!lazy_tgt_) return;
  wanted_.clear();
  for (std::size_t k = 0; k < src_.size(); ++k) {
    const auto j = static_cast<std::size_t>(match_[k]);
    if (match_d2_[k] <= max_d2_ && !tgt_done_[j]) {
      tgt_done_[j] = 1;
      wanted_.push_back(j);
    }
  }
  if (grid_pca_)
    grid_pca_into(target_, grid_map(), p_.grid_normal_radius_px, p_.covariance_epsilon, &wanted_,
                  n_tgt_, gicp_ ? &cov_tgt_ : nullptr, anchor_ ? &off_tgt_ : nullptr);
  else
    normals_of(*tree_, target_.points, wanted_, p_.normal_k, p_.covariance_epsilon, n_tgt_,
               gicp_ ? &cov_tgt_ : nullptr, anchor_ ? &off_tgt_ : nullptr);
}

// Rejectors: distance, normals, mutual, trimming.
void Aligner::reject() {
  pairs_.clear();
  std::optional<eval::NearestNeighbors> back;
  if (spec_.mutual) back.emplace(moved_f_);
  for (std::size_t k = 0; k < src_.size(); ++k) {
    if (!(match_d2_[k] <= max_d2_)) continue;
    const auto j = static_cast<std::size_t>(match_[k]);
    // A grid normal needs pixel neighbours: a lone target pixel has none to pair along.
    if ((projective_ || grid_pca_) && planes_ && n_tgt_[j].squaredNorm() == 0.0) continue;
    if (p_.normal_max_angle_deg > 0.0 && !n_src_.empty() && moved_n_[k].dot(n_tgt_[j]) < cos_max_)
      continue;
    if (back) {
      float d2 = 0.0f;
      if (back->nearest(target_.points[j], d2) != k) continue;
    }
    pairs_.push_back({k, j, std::sqrt(static_cast<double>(match_d2_[k]))});
  }
  if (p_.trim_fraction < 1.0 && !pairs_.empty()) {
    const auto keep = std::max<std::size_t>(
        6, static_cast<std::size_t>(std::ceil(p_.trim_fraction * pairs_.size())));
    if (keep < pairs_.size()) {
      std::nth_element(pairs_.begin(), pairs_.begin() + static_cast<long>(keep), pairs_.end(),
                       [](const Pair& a, const Pair& b) { return a.distance < b.distance; });
      pairs_.resize(keep);
    }
  }
}

// How much of the pair set changed since the last iteration: costs of different pair sets are
// not comparable, so the cost stop watches only a run of stable ones.
bool Aligner::pairs_stable(int it) {
  if (!(p_.cost_max_pairs_changed < 1.0)) return true;  // 1: every iteration counts
  partner_before_.swap(partner_);
  partner_.assign(src_.size(), -1);
  for (const Pair& q : pairs_) partner_[q.source] = static_cast<long>(q.target);
  if (it == 0) return false;
  std::size_t changed = 0, either = 0;
  for (std::size_t k = 0; k < src_.size(); ++k) {
    if (partner_[k] < 0 && partner_before_[k] < 0) continue;
    ++either;
    changed += partner_[k] != partner_before_[k] ? 1 : 0;
  }
  return either > 0 &&
         static_cast<double>(changed) <= p_.cost_max_pairs_changed * static_cast<double>(either);
}

// The residual (scalar for the plane residuals, a 3-vector otherwise) and its Jacobian at the
// source point `a` moved by (Rc, tc), with the pair's information matrix M for plane-to-plane.
double Aligner::residual_of(const Pair& q, const Eigen::Matrix3d& Rc, const Eigen::Vector3d& a,
                            Eigen::Vector3d& res, Eigen::Matrix<double, 3, 6>* J,
                            Eigen::Matrix3d& M) const {
  const Eigen::Vector3d b = target_.points[q.target].cast<double>();
  if (scalar_) {
    Eigen::Vector3d nrm = n_tgt_[q.target];
    if (spec_.residual == Residual::Symmetric) {
      const Eigen::Vector3d sum = Rc * n_src_[q.source] + nrm;
      if (sum.squaredNorm() > 1e-12) nrm = sum.normalized();
    }
    res = Eigen::Vector3d(nrm.dot(a - b) - (anchor_ ? off_tgt_[q.target] : 0.0), 0, 0);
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
  if (gicp_) {
    M = (cov_tgt_[q.target] + Rc * cov_src_[q.source] * Rc.transpose() +
         1e-9 * Eigen::Matrix3d::Identity())
            .inverse();
  } else {
    M.setIdentity();
  }
  return std::sqrt(res.dot(M * res));
}

double Aligner::rho(double d) const {
  return spec_.kernel == Kernel::None ? 0.5 * d * d
                                      : scale_ * scale_ * kernel_cost(spec_.kernel, d / scale_);
}

// The normal equations at this iteration's pairs, with the kernel's scale fixed or from the MAD
// of their residual norms (which needs every norm before any pair can be weighed).
System Aligner::linearize(const Eigen::Matrix3d& R) {
  norms_.resize(pairs_.size());
  res_all_.resize(pairs_.size());
  J_all_.resize(pairs_.size());
  M_all_.resize(pairs_.size());
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    norms_[i] =
        residual_of(pairs_[i], R, moved_[pairs_[i].source], res_all_[i], &J_all_[i], M_all_[i]);
  }
  scale_ = p_.kernel_scale_mm;
  if (spec_.kernel != Kernel::None && !(scale_ > 0.0)) {
    scale_ = kernel_constant(spec_.kernel) * 1.4826 * eval::median(norms_);
    if (!(scale_ > 1e-9)) scale_ = 1e-9;
  }
  System sys;
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const Eigen::Vector3d& res = res_all_[i];
    const Eigen::Matrix<double, 3, 6>& J = J_all_[i];
    const Eigen::Matrix3d& M = M_all_[i];
    sys.cost += rho(norms_[i]);
    const double w =
        spec_.kernel == Kernel::None ? 1.0 : kernel_weight(spec_.kernel, norms_[i] / scale_);
    if (w == 0.0) continue;
    if (scalar_) {
      const Vec6 j = J.row(0).transpose();
      sys.H += w * j * j.transpose();
      sys.g += w * j * res.x();
    } else {
      sys.H += w * J.transpose() * M * J;
      sys.g += w * J.transpose() * M * res;
    }
  }
  sys.cost /= static_cast<double>(pairs_.size());
  return sys;
}

// The robust cost of this iteration's pairs under another transform.
double Aligner::cost_at(const Eigen::Matrix4d& Tc) const {
  const Eigen::Matrix3d Rc = Tc.topLeftCorner<3, 3>();
  const Eigen::Vector3d tc = Tc.topRightCorner<3, 1>();
  Eigen::Vector3d res;
  Eigen::Matrix3d M;
  double c = 0.0;
  for (const Pair& q : pairs_)
    c += rho(residual_of(q, Rc, Rc * src_[q.source].cast<double>() + tc, res, nullptr, M));
  return c / static_cast<double>(pairs_.size());
}

// The step: Gauss-Newton, or Levenberg-Marquardt damped until it lowers the cost of these pairs;
// then a trust region on the turn: a linearised step from far off can overshoot so far that the
// next iteration finds no pairs, so the step keeps its direction and is shortened.
Vec6 Aligner::solve(const System& sys, const Eigen::Matrix4d& T) {
  Vec6 step;
  if (spec_.solver == Solver::GaussNewton) {
    step = sys.H.ldlt().solve(-sys.g);
  } else {
    if (lambda_ < 0.0) lambda_ = 1e-4;
    step.setZero();
    for (int attempt = 0; attempt < 10; ++attempt) {
      Mat6 A = sys.H;
      A.diagonal() *= 1.0 + lambda_;
      const Vec6 trial = A.ldlt().solve(-sys.g);
      if (trial.allFinite() && cost_at(twist(trial) * T) < sys.cost) {
        step = trial;
        lambda_ = std::max(lambda_ / 3.0, 1e-9);
        break;
      }
      lambda_ *= 4.0;
    }
  }
  if (p_.max_step_rotation_deg > 0.0 && step.allFinite()) {
    const double turn = step.head<3>().norm() * 180.0 / M_PI;
    if (turn > p_.max_step_rotation_deg) step *= p_.max_step_rotation_deg / turn;
  }
  return step;
}

RegistrationResult Aligner::run(const Eigen::Matrix4d& T_init) {
  RegistrationResult r;
  const auto t0 = std::chrono::steady_clock::now();
  const auto elapsed_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  };
  r.T_target_source = T_init;
  if (const std::string why = refusal(); !why.empty()) {
    r.status = "failed";
    r.reason = "failed";
    r.message = why;
    return r;
  }
  prepare_source();
  prepare_target();
  moved_.resize(src_.size());
  moved_n_.resize(n_src_.size());
  moved_f_.resize(src_.size());
  match_.resize(src_.size());
  match_d2_.resize(src_.size());
  partner_.assign(src_.size(), -1);
  Eigen::Matrix4d T = T_init;
  std::vector<double> costs;
  r.reason = "iterations";
  int it = 0;
  for (; it < p_.max_iterations; ++it) {
    if (elapsed_s() > p_.time_cap_s) {
      r.reason = "time_cap";
      break;
    }
    associate(it, T);
    reject();
    if (pairs_.size() < 6) {
      // Too few pairs to estimate a motion: the run has no result, whatever T is by now.
      r.status = "failed";
      r.reason = "no_correspondences";
      r.message = fmt::format(
          "{} pairs within the correspondence limit of {:g} mm (and the other rejectors) at "
          "iteration {}: at least 6 are needed",
          pairs_.size(), limit_mm(it), it + 1);
      break;
    }
    const bool stable = pairs_stable(it);
    const System sys = linearize(T.topLeftCorner<3, 3>());
    const Vec6 step = solve(sys, T);
    if (!step.allFinite()) {
      r.status = "failed";
      r.reason = "failed";
      r.message = "the linear system of an iteration is singular";
      break;
    }
    T = twist(step) * T;
    if (!stable) costs.clear();
    costs.push_back(sys.cost);
    const double turn_deg = step.head<3>().norm() * 180.0 / M_PI;
    if (step.tail<3>().norm() < p_.step_translation_mm && turn_deg < p_.step_rotation_deg) {
      r.reason = "transform";
      ++it;
      break;
    }
    if (cost_stalled(costs, p_.cost_window, p_.cost_relative_change)) {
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

}  // namespace

RegistrationResult align(const ChainSpec& spec, const ChainParams& p,
                         const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                         const Eigen::Matrix4d& T_init) {
  return Aligner(spec, p, source, target).run(T_init);
}

}  // namespace tb::reg::core
