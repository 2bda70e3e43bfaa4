// The thesis's five fine-registration methods (§4.5) on PCL 1.13.
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/icp_nl.h>
#include <pcl/registration/transformation_estimation_point_to_plane.h>

#include "pipeline/registration/pcl_run.hpp"

namespace tb::reg {
namespace {

// Pairs between partly overlapping views: with one-way nearest neighbours the lateral view's
// points beyond the frontal half all pull towards its border, and point-to-point ICP stalls
// several degrees off (point-to-plane less, but biased the same way). Mutual nearest neighbours
// only (PCL's reciprocal correspondences) leave those points out. The default profile uses them
// for M1, M2, M3 and M5; the thesis profile keeps PCL's default (one-way). GICP (M4) has no such
// switch. The measurements: docs/tuning.md, "Choices the code cites".
ParamSpec reciprocal_param() {
  return {"reciprocal", "0/1", "1: only mutual nearest neighbours are pairs", 1, 0, 0, 1};
}

// The stalled-cost stop, on in the default profile for the point-to-plane methods (M3, M5): their
// pair sets flicker once converged, so the step test alone runs them to the iteration cap.
// Point-to-point ICP (M1, M2) is still moving at the cap, along a shallow valley where the mean
// squared distance of the mutual pairs hardly falls: the rule would stop it short there
// (docs/tuning.md, "Choices the code cites").
void stop_on_stalled_cost(std::vector<ParamSpec>& params) {
  for (auto& s : params) {
    if (s.name == "cost_relative_change") s.default_value = 1e-4;
  }
}

// Point-to-point ICP converges linearly along the surface, so a 200-iteration cap ends most of
// its runs while they still move; at 1000 they end on the step test (docs/basins.md, "M1 and M2
// at the cap"). The cap stays as a guard against a run that never settles.
void allow_point_to_point_to_converge(std::vector<ParamSpec>& params) {
  for (auto& s : params) {
    if (s.name == "max_iterations") s.default_value = 1000;
  }
}

}  // namespace

using detail::NormalMethod;
using detail::PointMethod;
using detail::PointN;
using detail::PointT;

MethodInfo make_info_M1() {
  using Reg = pcl::IterativeClosestPoint<PointT, PointT, double>;
  auto params = common_params();
  allow_point_to_point_to_converge(params);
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
  allow_point_to_point_to_converge(params);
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
  stop_on_stalled_cost(params);
  params.push_back(detail::normal_k_param());
  params.push_back(reciprocal_param());
  return {"M3",
          "point-to-plane ICP (Chen & Medioni; linear least squares), "
          "pcl::IterativeClosestPointWithNormals",
          params, [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<NormalMethod<Reg>>(p, [](Reg& r, const Params& q) {
              r.setUseReciprocalCorrespondences(q.get("reciprocal") > 0.5);
            });
          }};
}

MethodInfo make_info_M4() {
  using Reg = pcl::GeneralizedIterativeClosestPoint<PointT, PointT, double>;
  auto params = common_params();
  for (auto& s : params) {
    // PCL's GICP constructor sets a 5 (mm here) correspondence distance: the thesis profile keeps
    // it, as it keeps PCL's defaults wherever the thesis is silent.
    if (s.name == "max_correspondence_mm") s.thesis_value = 5.0;
    // GICP runs its own loop, which stops on the step itself; the looser step of the ICP
    // methods stops it early on some views (docs/tuning.md, "Choices the code cites").
    if (s.name == "transformation_epsilon_mm2") s.default_value = 1e-6;
    if (s.name == "rotation_epsilon_deg") s.default_value = 1e-4;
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
  stop_on_stalled_cost(params);
  params.push_back(detail::normal_k_param());
  params.push_back(reciprocal_param());
  return {"M5",
          "point-to-plane ICP with Levenberg-Marquardt estimation, "
          "pcl::TransformationEstimationPointToPlane",
          params, [](const Params& p) -> std::unique_ptr<Method> {
            return std::make_unique<NormalMethod<Reg>>(p, [](Reg& r, const Params& q) {
              r.setUseReciprocalCorrespondences(q.get("reciprocal") > 0.5);
              r.setTransformationEstimation(
                  std::make_shared<pcl::registration::TransformationEstimationPointToPlane<
                      PointN, PointN, double>>());
            });
          }};
}

}  // namespace tb::reg
