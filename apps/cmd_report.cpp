#include <fmt/format.h>

#include "commands.hpp"
#include "reports/check.hpp"
#include "reports/report.hpp"

namespace tb::app {
namespace {

struct ReportArgs {
  std::string run, out, set = "auto";
};

struct CheckArgs {
  std::string run, baseline;
  bool update = false;
};

int run_report(const ReportArgs& a) {
  reports::ReportOptions o;
  o.run = a.run;
  o.out = a.out;
  o.set = a.set;
  const reports::ReportOutcome r = reports::write_report(o);
  fmt::print("{}\n", r.headline);
  fmt::print("wrote {} and {} ({} tables, {} figures; {} failed cells marked)\n",
             r.markdown.string(), r.html.string(), r.tables, r.figures, r.failed_cells);
  return 0;
}

int run_check(const CheckArgs& a) {
  if (a.update) {
    const int n = reports::update_baseline(a.run, a.baseline);
    fmt::print("wrote {} from {}/results.csv ({} cells)\n", a.baseline, a.run, n);
    return 0;
  }
  const reports::CheckOutcome c = reports::check_run(a.run, a.baseline);
  for (const auto& w : c.warnings) fmt::print("warning: {}\n", w);
  if (!c.findings.empty()) fmt::print("\n{}\n", c.table);
  fmt::print(
      "check {}: {} cells ({} marked hard) and {} metrics compared with {}; {} regression(s), "
      "{} improvement(s)\n",
      c.passed() ? "passed" : "FAILED", c.cells_compared, c.hard_cells, c.metrics_compared,
      a.baseline, c.regressions, c.improvements);
  return c.passed() ? 0 : 1;
}

}  // namespace

Runner add_report_command(CLI::App& app) {
  auto a = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand(
      "report",
      "Write the thesis-layout tables, figures and a Markdown/HTML report beside the thesis's "
      "numbers, from a run's results.csv alone");
  cmd->add_option("--run", a->run, "run folder (holds results.csv)")->required();
  cmd->add_option("--out", a->out, "output folder (default: the run folder)");
  cmd->add_option("--set", a->set,
                  "which thesis tables to compare with: main (5.1, 5.2, B.1, B.3-B.5), "
                  "independent (5.4, 5.5, B.2, B.6-B.8), or auto (from the dataset's name)")
      ->capture_default_str()
      ->check(CLI::IsMember({"auto", "main", "independent"}));
  return [a] { return run_report(*a); };
}

Runner add_check_command(CLI::App& app) {
  auto a = std::make_shared<CheckArgs>();
  auto* cmd = app.add_subcommand(
      "check",
      "Compare a run with a committed baseline (the CI accuracy gate): exit 1 on regression");
  cmd->add_option("--run", a->run, "run folder (holds results.csv)")->required();
  cmd->add_option("--baseline", a->baseline, "baseline file, e.g. reports/baselines/ci.yaml")
      ->required();
  cmd->add_flag(
      "--update", a->update,
      "rewrite the baseline from this run (deliberately: docs/cli.md, \"Updating the baseline\")");
  return [a] { return run_check(*a); };
}

}  // namespace tb::app
