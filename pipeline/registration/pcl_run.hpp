#pragma once

// PCL plumbing shared by the PCL-based methods. Include only from a method's .cpp: PCL's
// registration headers take ~40 s to compile.
//
// Every run (PCL_NOTES.md): clouds in millimetres, centred on the target's centroid (PCL's
// point-to-plane LLS does not de-mean and GICP does badly un-centred), squared translation
// epsilon, an explicit rotation epsilon, a fresh registration object per chunk of iterations,
// and the convergence state read back and recorded. Iterations run in chunks so that a
// wall-clock cap can stop a run that would go on for 1,000,000 iterations.

#include <pcl/features/normal_3d_omp.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/default_convergence_criteria.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "eval/nearest.hpp"
#include "pipeline/registration/method.hpp"
#include "pipeline/registration/nanoflann_search.hpp"
#include "pipeline/registration/stop_rule.hpp"

namespace tb::reg::detail {

// Read access to the iteration count PCL keeps protected.
template <class Base>
struct Exposed : Base {
  int iterations() const { return this->nr_iterations_; }
};

inline Eigen::Matrix4d translation(const Eigen::Vector3d& t) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topRightCorner<3, 1>() = t;
  return T;
}

template <class P>
typename pcl::PointCloud<P>::Ptr to_pcl(const cloud::ViewCloud& c, const Eigen::Vector3d& origin) {
  typename pcl::PointCloud<P>::Ptr out(new pcl::PointCloud<P>);
  out->resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) {
    const Eigen::Vector3d p = c.points[i].cast<double>() - origin;
    (*out)[i].x = static_cast<float>(p.x());
    (*out)[i].y = static_cast<float>(p.y());
    (*out)[i].z = static_cast<float>(p.z());
  }
  return out;
}

// Every `stride`-th point of a cloud (the source sampling of the default profile).
template <class P>
typename pcl::PointCloud<P>::Ptr strided(const typename pcl::PointCloud<P>::Ptr& c, int stride) {
  if (stride <= 1) return c;
  typename pcl::PointCloud<P>::Ptr out(new pcl::PointCloud<P>);
  for (std::size_t i = 0; i < c->size(); i += static_cast<std::size_t>(stride))
    out->push_back((*c)[i]);
  return out;
}

// Normals by PCA over k neighbours (OpenMP), turned towards the camera, which sits at -origin in
// the centred frame. NaN normals (too few neighbours) are left for PCL to skip.
inline void add_normals(pcl::PointCloud<pcl::PointNormal>& cloud, const Eigen::Vector3d& origin,
                        int k, bool nanoflann) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr xyz(new pcl::PointCloud<pcl::PointXYZ>);
  xyz->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i)
    (*xyz)[i] = pcl::PointXYZ(cloud[i].x, cloud[i].y, cloud[i].z);
  pcl::NormalEstimationOMP<pcl::PointXYZ, pcl::Normal> ne;
  if (nanoflann) ne.setSearchMethod(std::make_shared<NanoflannSearch<pcl::PointXYZ>>());
  ne.setInputCloud(xyz);
  ne.setKSearch(k);
  ne.setViewPoint(static_cast<float>(-origin.x()), static_cast<float>(-origin.y()),
                  static_cast<float>(-origin.z()));
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud[i].normal_x = normals[i].normal_x;
    cloud[i].normal_y = normals[i].normal_y;
    cloud[i].normal_z = normals[i].normal_z;
    cloud[i].curvature = normals[i].curvature;
  }
}

inline const char* reason_of(
    pcl::registration::DefaultConvergenceCriteria<double>::ConvergenceState s) {
  using S = pcl::registration::DefaultConvergenceCriteria<double>;
  switch (s) {
    case S::CONVERGENCE_CRITERIA_ITERATIONS:
      return "iterations";
    case S::CONVERGENCE_CRITERIA_TRANSFORM:
      return "transform";
    case S::CONVERGENCE_CRITERIA_ABS_MSE:
      return "abs_mse";
    case S::CONVERGENCE_CRITERIA_REL_MSE:
      return "rel_mse";
    case S::CONVERGENCE_CRITERIA_NO_CORRESPONDENCES:
      return "no_correspondences";
    case S::CONVERGENCE_CRITERIA_FAILURE_AFTER_MAX_ITERATIONS:
      return "iterations";
    case S::CONVERGENCE_CRITERIA_NOT_CONVERGED:
      return "not_converged";
  }
  return "unknown";
}

// Thrown from PCL's per-iteration callback to end a run there (the time cap, or a stalled cost):
// it carries the estimate of that iteration out of align(). Not a std::exception, so that no
// handler in between takes it.
struct StopInside {
  Eigen::Matrix4d T;
  const char* reason;
};

// The rigid motion that maps `from` onto `moved` (the same cloud, moved by the current estimate):
// Umeyama on up to 256 of its points, which is exact up to float rounding.
template <class Cloud>
Eigen::Matrix4d motion_between(const Cloud& from, const Cloud& moved) {
  const std::size_t n = std::min(from.size(), moved.size());
  const std::size_t step = std::max<std::size_t>(1, n / 256);
  Eigen::Matrix3Xd a(3, (n + step - 1) / step), b(3, (n + step - 1) / step);
  for (std::size_t i = 0, k = 0; i < n; i += step, ++k) {
    a.col(static_cast<Eigen::Index>(k)) = from[i].getVector3fMap().template cast<double>();
    b.col(static_cast<Eigen::Index>(k)) = moved[i].getVector3fMap().template cast<double>();
  }
  return Eigen::umeyama(a, b, false);
}

// The stalled-cost stop (reg::cost_stalled) on the mean squared distance of each iteration's
// pairs after its step.
class CostStall {
 public:
  CostStall(int window, double relative) : window_(window), relative_(relative) {}
  bool on() const { return window_ > 0 && relative_ > 0.0; }
  bool stalled(double cost) {
    costs_.push_back(cost);
    return cost_stalled(costs_, window_, relative_);
  }

 private:
  int window_;
  double relative_;
  std::vector<double> costs_;
};

// PCL calls this after each iteration (ICP and GICP alike). Past the time cap, or when the cost
// stalls, it ends align() with that iteration's estimate. Watching costs a pass over the pairs
// per iteration; with the stall rule off it changes no result.
template <class Reg>
void watch_iterations(Reg& reg, std::chrono::steady_clock::time_point t0, double cap_s,
                      CostStall stall) {
  if (!(cap_s < 1e300) && !stall.on()) return;
  std::function<typename Reg::UpdateVisualizerCallbackSignature> watch =
      [&reg, t0, cap_s, stall, first = true](const auto& moved, const pcl::Indices& src,
                                             const auto& target, const pcl::Indices& tgt) mutable {
        if (std::exchange(first, false)) return;  // the call at registration, before iterating
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() >= cap_s)
          throw StopInside{motion_between(*reg.getInputSource(), moved), "time_cap"};
        if (!stall.on() || src.empty() || src.size() != tgt.size()) return;
        double sum = 0.0;
        for (std::size_t i = 0; i < src.size(); ++i) {
          sum += (moved[static_cast<std::size_t>(src[i])].getVector3fMap() -
                  target[static_cast<std::size_t>(tgt[i])].getVector3fMap())
                     .squaredNorm();
        }
        if (stall.stalled(sum / static_cast<double>(src.size())))
          throw StopInside{motion_between(*reg.getInputSource(), moved), "cost"};
      };
  reg.registerVisualizationCallback(watch);
}

// The chunked run. `make(max_iterations)` returns a fresh, configured registration object with
// its inputs set (centred clouds); `has_criteria` says whether it reports PCL's convergence state
// (GICP runs its own loop and does not).
template <class Reg, class Make>
RegistrationResult run_chunked(Make make, bool has_criteria, const Params& p,
                               const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                               const Eigen::Matrix4d& T_init, const Eigen::Vector3d& origin) {
  RegistrationResult r;
  const auto t0 = std::chrono::steady_clock::now();
  if (source.size() < 3 || target.size() < 3) {
    r.status = "failed";
    r.reason = "failed";
    r.message = "fewer than 3 points in the " +
                std::string(source.size() < 3 ? "source" : "target") + " cloud";
    return r;
  }
  const auto max_iter = static_cast<long>(p.get("max_iterations"));
  const double cap_s = p.get("time_cap_s");
  const long chunk = std::max<long>(1, std::min<long>(max_iter, 200));
  // In the centred frame: T' = Tr(-o) T Tr(o).
  Eigen::Matrix4d T = translation(-origin) * T_init * translation(origin);
  const Eigen::Matrix4d T_start = T;
  long done = 0;
  try {
    for (;;) {
      const long n = std::min(chunk, max_iter - done);
      auto reg = make(static_cast<int>(n));
      watch_iterations(
          *reg, t0, cap_s,
          CostStall(static_cast<int>(p.get("cost_window")), p.get("cost_relative_change")));
      typename Reg::PointCloudSource aligned;
      std::string reason;
      try {
        reg->align(aligned, T);  // every method here runs in double
      } catch (const StopInside& stop) {
        reason = stop.reason;
        T = stop.T;
      }
      const int it = reg->iterations();
      done += it;
      if (reason.empty()) {
        T = reg->getFinalTransformation().template cast<double>();
        if (has_criteria) {
          reason = reason_of(reg->getConvergeCriteria()->getConvergenceState());
        } else {
          reason = it >= n ? "iterations" : "transform";
        }
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (reason == "iterations" && done < max_iter && elapsed < cap_s && it > 0) continue;
        if (reason == "iterations" && done < max_iter && it > 0) reason = "time_cap";
      }
      if (!T.allFinite()) {
        r.status = "failed";
        r.reason = "failed";
        r.message = "the estimated transform is not finite";
        T = T_start;
      }
      r.reason = r.ok() ? reason : r.reason;
      break;
    }
  } catch (const std::exception& e) {
    r.status = "failed";
    r.reason = "failed";
    r.message = std::string("PCL: ") + e.what();
  }
  r.iterations = static_cast<int>(done);
  r.iteration_cap_hit = r.reason == "iterations";
  r.converged = r.ok() && (r.reason == "transform" || r.reason == "rel_mse" ||
                           r.reason == "abs_mse" || r.reason == "cost");
  r.identity_flag = r.ok() && T == T_start;
  r.T_target_source = translation(origin) * T * translation(-origin);
  r.time_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

// The neighbour search of a registration object (nanoflann_search): PCL builds the trees from
// its inputs, the source's again whenever it moves.
template <class P, class Reg>
void set_search(Reg& reg, const Params& p) {
  if (p.get("nanoflann_search") < 0.5) return;
  const double limit = p.get("max_correspondence_mm");
  reg.setSearchMethodTarget(std::make_shared<NanoflannSearch<P>>(limit));
  reg.setSearchMethodSource(std::make_shared<NanoflannSearch<P>>(limit));
}

// Applies the shared stop criteria to an ICP-family object.
template <class Reg>
void set_criteria(Reg& reg, const Params& p, int max_iterations) {
  reg.setMaximumIterations(max_iterations);
  reg.setTransformationEpsilon(p.get("transformation_epsilon_mm2"));
  reg.setTransformationRotationEpsilon(std::cos(p.get("rotation_epsilon_deg") * M_PI / 180.0));
  reg.setEuclideanFitnessEpsilon(p.get("fitness_epsilon"));
  reg.setMaxCorrespondenceDistance(std::min(p.get("max_correspondence_mm"), 1e150));
}

using PointT = pcl::PointXYZ;
using PointN = pcl::PointNormal;

inline ParamSpec normal_k_param() {
  return {"normal_k", "", "neighbours for the PCA normals (OpenMP)", 20, 20, 3, 500};
}

// M1, M2, M4: points only.
template <class Reg>
class PointMethod : public Method {
 public:
  using Configure = std::function<void(Reg&, const Params&)>;
  PointMethod(Params p, Configure configure, bool has_criteria)
      : p_(std::move(p)), configure_(std::move(configure)), has_criteria_(has_criteria) {}

  RegistrationResult align(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                           const Eigen::Matrix4d& T_init) const override {
    const Eigen::Vector3d origin = target.centroid().cast<double>();
    const auto src =
        strided<PointT>(to_pcl<PointT>(source, origin), static_cast<int>(p_.get("source_stride")));
    const auto tgt = to_pcl<PointT>(target, origin);
    auto make = [&](int iterations) {
      auto reg = std::make_unique<Exposed<Reg>>();
      detail::set_criteria(*reg, p_, iterations);
      detail::set_search<PointT>(*reg, p_);
      configure_(*reg, p_);
      reg->setInputSource(src);
      reg->setInputTarget(tgt);
      return reg;
    };
    return detail::run_chunked<Exposed<Reg>>(make, has_criteria_, p_, source, target, T_init,
                                             origin);
  }

 private:
  Params p_;
  Configure configure_;
  bool has_criteria_;
};

// M3, M5: points with normals.
template <class Reg>
class NormalMethod : public Method {
 public:
  using Configure = std::function<void(Reg&, const Params&)>;
  NormalMethod(Params p, Configure configure)
      : p_(std::move(p)), configure_(std::move(configure)) {}

  RegistrationResult align(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                           const Eigen::Matrix4d& T_init) const override {
    const Eigen::Vector3d origin = target.centroid().cast<double>();
    auto src = to_pcl<PointN>(source, origin);
    const auto tgt = to_pcl<PointN>(target, origin);
    const int k = static_cast<int>(p_.get("normal_k"));
    if (source.size() > static_cast<std::size_t>(k) &&
        target.size() > static_cast<std::size_t>(k)) {
      const bool nanoflann = p_.get("nanoflann_search") > 0.5;
      add_normals(*src, origin, k, nanoflann);  // on the whole cloud, then sampled
      add_normals(*tgt, origin, k, nanoflann);
    }
    src = strided<PointN>(src, static_cast<int>(p_.get("source_stride")));
    auto make = [&](int iterations) {
      auto reg = std::make_unique<Exposed<Reg>>();
      detail::set_criteria(*reg, p_, iterations);
      detail::set_search<PointN>(*reg, p_);
      configure_(*reg, p_);
      reg->setInputSource(src);
      reg->setInputTarget(tgt);
      return reg;
    };
    return detail::run_chunked<Exposed<Reg>>(make, true, p_, source, target, T_init, origin);
  }

 private:
  Params p_;
  Configure configure_;
};

}  // namespace tb::reg::detail
