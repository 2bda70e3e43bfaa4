#include "reports/pose_summary.hpp"

namespace tb::reports {

CsvRow pose_summary_header() {
  return {"pose",     "success_rate_pct",    "distance_error_mean_pct", "distance_error_std_pct",
          "patients", "success_ci95_lo_pct", "success_ci95_hi_pct"};
}

CsvRow pose_summary_row(const std::string& pose, const eval::PoseRate& rate) {
  return {pose,
          fixed(rate.success_rate_pct, 1),
          fixed(rate.distance_error_mean_pct, 1),
          fixed(rate.distance_error_std_pct, 1),
          std::to_string(rate.patients),
          fixed(rate.success_ci95_lo_pct, 1),
          fixed(rate.success_ci95_hi_pct, 1)};
}

}  // namespace tb::reports
