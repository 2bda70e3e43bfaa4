#pragma once

// The convergence-basin study's figures and page (docs/basins.md), from its CSV files alone:
// OUT/figures/basins_success.{png,svg,pdf} (success vs perturbation per method, with Wilson's
// 95 % bands), OUT/figures/basins_cdf.{png,svg,pdf} (the cumulative distribution of the final
// rotation error per method, every level pooled) and OUT/basins.md (the radius and summary
// tables, the figures).

#include <filesystem>

namespace tb::reports {

// Reads OUT/basins.csv, basins_summary.csv and basins_radius.csv; returns the figures written
// (0 without gnuplot, which the page then says).
int write_basins_report(const std::filesystem::path& out);

// `compare --basins OUT` (docs/basins.md, "Paired comparisons"): at each level, each method's
// runs paired with the baseline method's from the same starts (pair × draw). Writes
// OUT/basins_compare.csv and returns a readable table. The baseline defaults to the study's
// first method; an unknown one is an error naming --baseline.
std::string compare_basins(const std::filesystem::path& out, std::string baseline,
                           double alpha = 0.05);

}  // namespace tb::reports
