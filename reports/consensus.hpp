#pragma once

// The methods of one (patient, scenario) group register the same lateral views from the same
// coarse start: where one of them ends far from what most of the others agree on, it is the one
// to distrust, without any truth (docs/quality.md). Each row's `estimate_<side>` holds its final
// transform; the group's medoid (the estimate with the smallest summed distance to the others,
// rotation and displacement each in units of its bound) is the consensus. A row deviating from it
// by more than the bounds, or a group where fewer than half of the methods agree with it, is
// suspect, with the reason added to the row's own. Idempotent: the runner applies it when it writes
// the results in sweep order, the report again on whatever rows it reads.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "reports/results.hpp"

namespace tb::reports {

struct ConsensusBounds {
  double max_deviation_deg = 2.5;
  double max_deviation_mm = 12.0;
  // The displacement is measured at this point of the lateral camera's frame: on the optical
  // axis where the body stands (the presets' cameras are 0.8-1.5 m from the turn's axis).
  double probe_depth_mm = 1000.0;
};

// suspect_reasons' reasons ("; "-separated), empty ones dropped.
std::vector<std::string> split_reasons(const std::string& text);

// "qw qx qy qz tx ty tz" (results.csv's estimate_<side>), and back; nullopt on malformed text.
std::string format_estimate(const Eigen::Matrix4d& T);
std::optional<Eigen::Matrix4d> parse_estimate(const std::string& text);

// Sets method_deviation_<side>_{deg,mm} and methods_agree_<side> on every ok row of a group of
// at least 3 methods with estimates, and updates suspect / suspect_reasons.
void apply_method_consensus(std::vector<ResultRow>& rows, const ConsensusBounds& bounds = {});

}  // namespace tb::reports
