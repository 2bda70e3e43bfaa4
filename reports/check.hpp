#pragma once

// `torsobench check`: the CI accuracy gate. Compares a run's results.csv with a committed
// baseline (reports/baselines/ci.yaml): per-metric tolerances, a readable diff, and a verdict.
// A regression is a cell that newly fails or is missing, a pose newly missed, or a metric worse
// than the baseline by more than its tolerance. `update` rewrites the baseline from the run,
// keeping the baseline's tolerances (or the defaults below for a new file).

#include <filesystem>
#include <string>
#include <vector>

namespace tb::reports {

struct Tolerance {
  std::string metric;  // a results.csv column
  bool higher_is_worse = true;
  double tolerance = 0.0;  // allowed worsening, in the metric's unit
};

// mean distances +0.2 mm (both ways and inside the footprint), Hausdorff +2 mm, F-score at 5 mm
// -1 point, Jaccard -0.02, pose hits -0 (no pose newly missed), rotation errors +0.5 deg,
// translation errors +2 mm.
std::vector<Tolerance> default_tolerances();

struct CheckFinding {
  std::string cell;    // patient/scenario/method
  std::string metric;  // a column, or "status" / "cell"
  std::string baseline, run;
  double change = 0.0;  // run - baseline (0 for status findings)
  double tolerance = 0.0;
  bool regression = false;  // else an improvement beyond the tolerance, or a note
  std::string note;
};

struct CheckOutcome {
  int cells_compared = 0, metrics_compared = 0;
  int regressions = 0, improvements = 0;
  int hard_cells = 0;  // baseline cells marked hard (a pose missed, a view beyond 2 deg / 10 mm)
  std::vector<CheckFinding> findings;  // regressions first
  std::vector<std::string> warnings;   // e.g. the configuration hash differs
  std::string table;                   // the findings as a readable text table
  bool passed() const { return regressions == 0; }
};

// Throws std::runtime_error naming the file when the run or the baseline cannot be read.
CheckOutcome check_run(const std::filesystem::path& run_dir, const std::filesystem::path& baseline);

// Writes `baseline` from the run's results.csv (atomically). Returns the number of cells.
int update_baseline(const std::filesystem::path& run_dir, const std::filesystem::path& baseline);

}  // namespace tb::reports
