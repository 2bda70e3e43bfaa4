#pragma once

// `torsobench report`: everything derived from a run's results.csv alone (docs/cli.md):
// the thesis-layout tables (5.1, 5.2 or 5.4, 5.5 for an independent set, B.1-B.24) as CSV,
// figures like thesis 5.1-5.4 (PNG and SVG), the tables of metrics the thesis did not have
// (transform errors, distance percentiles, failed cells) and a report in Markdown and HTML that
// puts each of our tables beside the thesis's reported values with the differences.

#include <filesystem>
#include <string>

namespace tb::reports {

enum class ThesisSet {
  Main,         // tables 5.1, 5.2, B.1, B.3-B.5 (the thesis's main patients)
  Independent,  // tables 5.4, 5.5, B.2, B.6-B.8 (its independent set)
};

struct ReportOptions {
  std::filesystem::path run;            // the run folder: results.csv (and run.yaml)
  std::filesystem::path out;            // default: the run folder
  std::filesystem::path reference_dir;  // default: default_reference_dir()
  // nullptr-like "auto": Independent when the run's dataset name says "independent".
  std::string set = "auto";  // auto | main | independent
};

struct ReportOutcome {
  std::filesystem::path markdown, html;
  int tables = 0, figures = 0;
  int failed_cells = 0;
  int suspect_cells = 0;
  std::string headline;  // a Markdown table: mean distance reference->model per scenario x method
};

// Throws std::runtime_error naming the file when results.csv is missing or not of this schema.
ReportOutcome write_report(const ReportOptions& options);

}  // namespace tb::reports
