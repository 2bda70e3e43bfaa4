#pragma once

// `torsobench basins` (docs/basins.md): the convergence-basin protocol
// (pipeline/registration/basins.hpp) over a folder of exported pairs and a list of methods,
// parallel over pairs, into OUT/basins.csv (one row per pair × method × level × draw, appended
// and flushed as each finishes, so that --resume computes only the missing ones), then
// OUT/basins_summary.csv (per method and level), OUT/basins_radius.csv (per method) and the
// page OUT/basins.md with its figures (reports/basins_report.hpp).

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "pipeline/registration/basins.hpp"

namespace tb::sweep {

struct BasinStudyOptions {
  std::filesystem::path pairs, out;
  std::vector<std::string> methods;
  // One per method (its profile and overrides); empty: every method with `profile`'s values.
  std::vector<reg::MethodConfig> configs;
  std::string profile = "default";
  reg::BasinProtocol protocol;
  int jobs = 1;
  bool resume = false, fresh = false;
  std::function<void(const std::string&)> on_log;
};

struct BasinStudyOutcome {
  int pairs = 0, trials = 0, computed = 0, resumed = 0;
  double seconds = 0.0;
  std::vector<reg::BasinCell> cells;
  std::vector<double> radii;           // per method, options.methods order
  std::vector<double> method_seconds;  // registration time summed, per method
  std::vector<int> method_trials;      // computed now, per method
  int figures = 0;                     // OUT/figures/basins_*.png|svg|pdf, shown in OUT/basins.md
};

// Throws before any work on a bad option (naming it), an unknown method (naming --method), a
// pair without T_true.txt, an existing basins.csv without --resume/--fresh, or one made with
// another protocol.
BasinStudyOutcome run_basin_study(const BasinStudyOptions& options);

}  // namespace tb::sweep
