// The thesis's five fine-registration methods (§4.5) on PCL 1.13.
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/icp_nl.h>
#include <pcl/registration/transformation_estimation_point_to_plane.h>

#include "pipeline/registration/pcl_run.hpp"

namespace tb::reg {
namespace {

using detail::Exposed;
using PointT = pcl::PointXYZ;
using PointN = pcl::PointNormal;

ParamSpec normal_k_param() {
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
    const auto src = detail::to_pcl<PointT>(source, origin);
    const auto tgt = detail::to_pcl<PointT>(target, origin);
    auto make = [&](int iterations) {
      auto reg = std::make_unique<Exposed<Reg>>();
      detail::set_criteria(*reg, p_, iterations);
      configure_(*reg, p_);
      reg->setInputSource(src);
      reg->setInputTarget(tgt);
      return reg;
    };
    return detail::run_chunked<Exposed<Reg>>(make, has_criteria_, p_, source, target, T_init, origin);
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
  NormalMethod(Params p, Configure configure) : p_(std::move(p)), configure_(std::move(configure)) {}

  RegistrationResult align(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                           const Eigen::Matrix4d& T_init) const override {
    const Eigen::Vector3d origin = target.centroid().cast<double>();
    const auto src = detail::to_pcl<PointN>(source, origin);
    const auto tgt = detail::to_pcl<PointN>(target, origin);
    const int k = static_cast<int>(p_.get("normal_k"));
    if (source.size() > static_cast<std::size_t>(k) && target.size() > static_cast<std::size_t>(k)) {
      detail::add_normals(*src, origin, k);
      detail::add_normals(*tgt, origin, k);
    }
    auto make = [&](int iterations) {
      auto reg = std::make_unique<Exposed<Reg>>();
      detail::set_criteria(*reg, p_, iterations);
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

}  // namespace

MethodInfo make_info_M1() {
  using Reg = pcl::IterativeClosestPoint<PointT, PointT, double>;
  auto params = common_params();
  params.push_back({"reciprocal", "0/1", "1: only mutual nearest neighbours are pairs", 0, 0, 0, 1});
  return {"M1", "point-to-point ICP (Besl & McKay; SVD estimation), pcl::IterativeClosestPoint", params,
          [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<PointMethod<Reg>>(
                p, [](Reg& r, const Params& q) { r.setUseReciprocalCorrespondences(q.get("reciprocal") > 0.5); }, true);
          }};
}

MethodInfo make_info_M2() {
  using Reg = pcl::IterativeClosestPointNonLinear<PointT, PointT, double>;
  return {"M2", "ICP non-linear: point-to-point with Levenberg-Marquardt estimation, pcl::IterativeClosestPointNonLinear (double)",
          common_params(), [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<PointMethod<Reg>>(p, [](Reg&, const Params&) {}, true);
          }};
}

MethodInfo make_info_M3() {
  using Reg = pcl::IterativeClosestPointWithNormals<PointN, PointN, double>;
  auto params = common_params();
  params.push_back(normal_k_param());
  return {"M3", "point-to-plane ICP (Chen & Medioni; linear least squares), pcl::IterativeClosestPointWithNormals", params,
          [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<NormalMethod<Reg>>(p, [](Reg&, const Params&) {});
          }};
}

MethodInfo make_info_M4() {
  using Reg = pcl::GeneralizedIterativeClosestPoint<PointT, PointT, double>;
  auto params = common_params();
  for (auto& s : params) {
    // PCL's GICP constructor sets a 5 (mm here) correspondence distance: the thesis profile keeps
    // it, as it keeps PCL's defaults wherever the thesis is silent.
    if (s.name == "max_correspondence_mm") s.thesis_value = 5.0;
  }
  params.push_back({"correspondence_randomness", "", "neighbours for each point's covariance", 20, 20, 3, 200});
  params.push_back({"max_optimizer_iterations", "", "BFGS iterations per ICP iteration", 20, 20, 1, 1000});
  params.push_back({"gicp_rotation_epsilon", "rad", "GICP's own rotation convergence threshold", 2e-3, 2e-3, 0, 1});
  return {"M4", "Generalized-ICP (Segal et al.; plane-to-plane with BFGS), pcl::GeneralizedIterativeClosestPoint", params,
          [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<PointMethod<Reg>>(
                p,
                [](Reg& r, const Params& q) {
                  r.setCorrespondenceRandomness(static_cast<int>(q.get("correspondence_randomness")));
                  r.setMaximumOptimizerIterations(static_cast<int>(q.get("max_optimizer_iterations")));
                  r.setRotationEpsilon(q.get("gicp_rotation_epsilon"));
                },
                false);
          }};
}

MethodInfo make_info_M5() {
  using Reg = pcl::IterativeClosestPoint<PointN, PointN, double>;
  auto params = common_params();
  params.push_back(normal_k_param());
  return {"M5", "point-to-plane ICP with Levenberg-Marquardt estimation, pcl::TransformationEstimationPointToPlane", params,
          [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<NormalMethod<Reg>>(p, [](Reg& r, const Params&) {
              r.setTransformationEstimation(
                  std::make_shared<pcl::registration::TransformationEstimationPointToPlane<PointN, PointN, double>>());
            });
          }};
}

}  // namespace tb::reg
