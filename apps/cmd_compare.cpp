#include <fmt/format.h>

#include <stdexcept>

#include "commands.hpp"
#include "reports/basins_report.hpp"
#include "reports/compare.hpp"

namespace tb::app {
namespace {

struct CompareArgs {
  std::string run, against, baseline, by = "scenario", out, basins;
  std::vector<std::string> metrics, ties;
  double level = 0.95, alpha = 0.05;
  int resamples = 10000;
  std::uint64_t seed = 1;
};

int run_compare(const CompareArgs& a) {
  if (!a.basins.empty()) {
    if (!a.run.empty() || !a.against.empty())
      throw std::invalid_argument("--basins compares a basins study's methods: not with --run");
    fmt::print("{}", reports::compare_basins(a.basins, a.baseline, a.alpha));
    return 0;
  }
  if (a.run.empty()) throw std::invalid_argument("compare: give --run (or --basins)");
  reports::CompareOptions o;
  o.run = a.run;
  o.against = a.against;
  o.baseline = a.baseline;
  o.metrics = a.metrics;
  o.by = a.by;
  o.level = a.level;
  o.alpha = a.alpha;
  o.resamples = a.resamples;
  o.seed = a.seed;
  o.out = a.out;
  for (const auto& t : a.ties) {
    const auto eq = t.find('=');
    double v = 0.0;
    try {
      if (eq == std::string::npos) throw std::invalid_argument("no '='");
      std::size_t used = 0;
      v = std::stod(t.substr(eq + 1), &used);
      if (used != t.size() - eq - 1) throw std::invalid_argument("trailing text");
    } catch (const std::exception&) {
      throw std::invalid_argument("--tie " + t +
                                  ": expected COLUMN=VALUE, e.g. "
                                  "mean_ref_to_model_mm=0.05");
    }
    o.tie_tolerance[t.substr(0, eq)] = v;
  }
  const reports::CompareOutcome c = reports::compare_runs(o);
  fmt::print("{}\n", c.table);
  fmt::print("wrote {}{} ({} comparisons, {} critical-difference diagrams)\n", c.csv.string(),
             c.friedman_csv.empty() ? "" : " and " + c.friedman_csv.string(), c.rows.size(),
             c.figures.size());
  return 0;
}

}  // namespace

Runner add_compare_command(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  auto* cmd = app.add_subcommand(
      "compare",
      "Paired comparison of methods over patients from a run's results.csv (or of two runs' "
      "same cells): differences with bootstrap intervals, wins/ties/losses, Wilcoxon with "
      "Holm's correction, Friedman ranks and a critical-difference diagram");
  cmd->add_option("--run", a->run, "run folder (holds results.csv)");
  cmd->add_option("--basins", a->basins,
                  "a `basins` study's folder: its methods paired run by run (pair x draw) with "
                  "--baseline's at each level (docs/basins.md)");
  cmd->add_option("--against", a->against,
                  "a second run folder: pair each cell of --run with the same cell there "
                  "(difference = run - against)");
  cmd->add_option("--baseline", a->baseline,
                  "the method every other one is compared with (default: the run's first)");
  cmd->add_option("--metric", a->metrics,
                  "a results.csv column to compare (repeatable; default: mean_ref_to_model_mm, "
                  "mean_model_to_ref_footprint_mm, fscore_5mm_pct, the rotation and "
                  "translation errors, time_registration_ms)");
  cmd->add_option("--by", a->by,
                  "scenario: compare within each scenario; all: pool the scenarios (pairs are "
                  "patient x scenario)")
      ->capture_default_str()
      ->check(CLI::IsMember({"scenario", "all"}));
  cmd->add_option("--tie", a->ties,
                  "COLUMN=VALUE: differences within VALUE count as ties (repeatable; defaults "
                  "in docs/compare.md)");
  cmd->add_option("--level", a->level, "bootstrap interval level")
      ->capture_default_str()
      ->check(CLI::Range(0.5, 0.999));
  cmd->add_option("--resamples", a->resamples, "bootstrap resamples")
      ->capture_default_str()
      ->check(CLI::Range(100, 1000000));
  cmd->add_option("--seed", a->seed, "bootstrap seed")->capture_default_str();
  cmd->add_option("--alpha", a->alpha, "significance level of the verdicts (Holm-adjusted p)")
      ->capture_default_str()
      ->check(CLI::Range(0.0001, 0.5));
  cmd->add_option("--out", a->out, "output folder (default: RUN/compare)");
  return [a] { return run_compare(*a); };
}

}  // namespace tb::app
