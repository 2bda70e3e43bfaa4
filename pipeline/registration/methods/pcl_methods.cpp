// The thesis's five fine-registration methods (§4.5) on PCL 1.13.
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/icp_nl.h>
#include <pcl/registration/transformation_estimation_point_to_plane.h>

#include "pipeline/registration/pcl_run.hpp"

namespace tb::reg {
namespace {

// Point-to-point pairs between partly overlapping views: with one-way nearest neighbours the
// lateral view's points beyond the frontal half all pull towards its border and the estimate
// stalls 5-12° off (measured on thesis7, S2); mutual nearest neighbours only (PCL's reciprocal
// correspondences) leave those out. The default profile uses them; the thesis profile keeps
// PCL's default (one-way).
ParamSpec reciprocal_param() {
  return {"reciprocal", "0/1", "1: only mutual nearest neighbours are pairs", 1, 0, 0, 1};
}

}  // namespace

using detail::NormalMethod;
using detail::PointMethod;
using detail::PointN;
using detail::PointT;

MethodInfo make_info_M1() {
  using Reg = pcl::IterativeClosestPoint<PointT, PointT, double>;
  auto params = common_params();
  params.push_back(reciprocal_param());
  return {"M1", "point-to-point ICP (Besl & McKay; SVD estimation), pcl::IterativeClosestPoint",
          params, [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<PointMethod<Reg>>(
                p,
                [](Reg& r, const Params& q) {
                  r.setUseReciprocalCorrespondences(q.get("reciprocal") > 0.5);
                },
                true);
          }};
}

MethodInfo make_info_M2() {
  using Reg = pcl::IterativeClosestPointNonLinear<PointT, PointT, double>;
  auto params = common_params();
  params.push_back(reciprocal_param());
  return {"M2",
          "ICP non-linear: point-to-point with Levenberg-Marquardt estimation, "
          "pcl::IterativeClosestPointNonLinear (double)",
          params, [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<PointMethod<Reg>>(
                p,
                [](Reg& r, const Params& q) {
                  r.setUseReciprocalCorrespondences(q.get("reciprocal") > 0.5);
                },
                true);
          }};
}

MethodInfo make_info_M3() {
  using Reg = pcl::IterativeClosestPointWithNormals<PointN, PointN, double>;
  auto params = common_params();
  params.push_back(detail::normal_k_param());
  return {"M3",
          "point-to-plane ICP (Chen & Medioni; linear least squares), "
          "pcl::IterativeClosestPointWithNormals",
          params, [](const Params& p) -> std::unique_ptr<Method> {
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
  params.push_back(
      {"correspondence_randomness", "", "neighbours for each point's covariance", 20, 20, 3, 200});
  params.push_back(
      {"max_optimizer_iterations", "", "BFGS iterations per ICP iteration", 20, 20, 1, 1000});
  params.push_back({"gicp_rotation_epsilon", "rad", "GICP's own rotation convergence threshold",
                    2e-3, 2e-3, 0, 1});
  return {
      "M4",
      "Generalized-ICP (Segal et al.; plane-to-plane with BFGS), "
      "pcl::GeneralizedIterativeClosestPoint",
      params, [](const Params& p) -> std::unique_ptr<Method> {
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
  params.push_back(detail::normal_k_param());
  return {"M5",
          "point-to-plane ICP with Levenberg-Marquardt estimation, "
          "pcl::TransformationEstimationPointToPlane",
          params, [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<NormalMethod<Reg>>(p, [](Reg& r, const Params&) {
              r.setTransformationEstimation(
                  std::make_shared<pcl::registration::TransformationEstimationPointToPlane<
                      PointN, PointN, double>>());
            });
          }};
}

}  // namespace tb::reg
