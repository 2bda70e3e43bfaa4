#pragma once

// The value every registration returns (a failure is a status, not an exception:
// docs/architecture.md).

#include <Eigen/Core>
#include <limits>
#include <string>

namespace tb::reg {

struct RegistrationResult {
  Eigen::Matrix4d T_target_source = Eigen::Matrix4d::Identity();  // maps source into target
  bool converged = false;  // stopped by a convergence criterion, not by a cap or a failure
  std::string reason;  // transform | rotation | rel_mse | abs_mse | cost | iterations | time_cap |
                       // no_correspondences | failed
  int iterations = 0;
  double fitness =
      std::numeric_limits<double>::quiet_NaN();  // PCL's fitness: mean squared NN distance, mm²
  double inlier_rms_mm =
      std::numeric_limits<double>::quiet_NaN();  // RMS NN distance within kScoreDistanceMm
  // The share of source points within kScoreDistanceMm of the target, in %.
  double overlap_pct = std::numeric_limits<double>::quiet_NaN();
  // (fitness, inlier RMS and overlap are set by the stage that calls the method: score_result)
  double time_ms = 0.0;
  std::string status = "ok";  // ok | failed
  std::string message;
  bool identity_flag = false;  // the method returned its initial guess exactly (no motion at all)
  bool iteration_cap_hit = false;  // stopped by max_iterations

  bool ok() const { return status == "ok"; }
};

}  // namespace tb::reg
