#pragma once

// The pose-selection summary in the layout of thesis table 5.1, as `torsobench poses` writes it
// to pose_summary.csv and the report to its table_5_1 / table_5_4.

#include <string>

#include "eval/pose_hits.hpp"
#include "reports/csv.hpp"

namespace tb::reports {

// pose,success_rate_pct,distance_error_mean_pct,distance_error_std_pct,patients, then the 95 %
// Wilson interval of the success rate: success_ci95_lo_pct,success_ci95_hi_pct.
CsvRow pose_summary_header();
CsvRow pose_summary_row(const std::string& pose, const eval::PoseRate& rate);

}  // namespace tb::reports
