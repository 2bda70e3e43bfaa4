#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "commands.hpp"
#include "options.hpp"
#include "pipeline/model/stage_options.hpp"
#include "scenarios/runner.hpp"

namespace tb::app {
namespace {

namespace fs = std::filesystem;

struct SweepArgs {
  std::string dataset, sweep = "thesis", out;
  int jobs = 2;
  bool resume = false, fresh = false, no_models = false;
  std::string stages;  // a YAML file with `stages:`, on top of the sweep's own
  std::string shard;   // I/N; empty: SLURM_ARRAY_TASK_ID/COUNT when set, else the whole sweep
};

std::string duration_text(double s) {
  if (s < 0) return "?";
  const int t = static_cast<int>(s + 0.5);
  return t >= 3600 ? fmt::format("{}h{:02d}m", t / 3600, t / 60 % 60)
                   : fmt::format("{}m{:02d}s", t / 60, t % 60);
}

int run_sweep_command(const SweepArgs& a) {
  sweep::SweepOptions o;
  o.dataset = a.dataset;
  o.out = a.out;
  o.config = scenarios::load_sweep(scenarios::sweep_file(a.sweep));
  if (!a.stages.empty()) o.config.stages = model::load_stages_file(a.stages, o.config.stages);
  o.jobs = a.jobs;
  o.resume = a.resume;
  o.fresh = a.fresh;
  o.save_models = !a.no_models;
  o.shard = a.shard.empty() ? scenarios::shard_from_environment()
                            : std::optional<scenarios::Shard>(scenarios::parse_shard(a.shard));
  const bool tty = isatty(fileno(stderr)) != 0;
  o.on_log = [tty](const std::string& line) {
    // The per-cell lines go to the log file; on a terminal the bar shows them instead.
    if (tty && line.rfind('[', 0) == 0) return;
    fmt::print(tty ? "\r\033[K{}\n" : "{}\n", line);
    std::fflush(stdout);
  };
  if (tty) {
    o.on_progress = [](const sweep::Progress& p) {
      const int width = 30;
      const int filled = p.total > 0 ? width * p.done / p.total : width;
      fmt::print(stderr, "\r\033[K[{}{}] {}/{} ETA {}  {} {}", std::string(filled, '#'),
                 std::string(width - filled, '.'), p.done, p.total, duration_text(p.eta_seconds),
                 p.cell, p.status);
      std::fflush(stderr);
    };
  }
  const sweep::SweepOutcome r = sweep::run_sweep(o);
  if (tty) fmt::print(stderr, "\n");
  if (r.interrupted_by != 0) {
    fmt::print(stderr,
               "interrupted: {} of {} cells are in {}; to finish the run:\n  torsobench sweep "
               "--dataset {} --sweep {} --out {}{}{} --resume\n",
               r.computed + r.resumed, r.cells, r.results.string(), a.dataset, a.sweep, a.out,
               a.stages.empty() ? "" : " --stages " + a.stages,
               o.shard ? " --shard " + o.shard->text() : std::string());
    return 128 + r.interrupted_by;  // 130 for SIGINT, 143 for SIGTERM, as a shell reports them
  }
  fmt::print("wrote {} ({} cells: {} computed, {} resumed; {} failed) in {}\n", r.results.string(),
             r.cells, r.computed, r.resumed, r.failed, duration_text(r.seconds));
  return 0;  // failed cells are data (rows with their message), not a failure of the sweep
}

}  // namespace

Runner add_sweep_command(CLI::App& app) {
  auto a = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand(
      "sweep",
      "Run every patient x scenario x method cell of a sweep (scenarios/thesis.yaml, ci.yaml) "
      "into OUT/results.csv, with the models and a log");
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--sweep", a->sweep,
                  "sweep name (thesis, ci: from the scenarios folder) or a YAML file")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "run folder (created), e.g. runs/NAME")->required();
  cmd->add_option("--jobs", a->jobs, "cells run in parallel")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  auto* resume = cmd->add_flag("--resume", a->resume,
                               "keep the finished cells of OUT/results.csv, compute the rest");
  cmd->add_flag("--fresh", a->fresh, "replace an existing OUT/results.csv")->excludes(resume);
  cmd->add_flag("--no-models", a->no_models, "do not write OUT/models/<patient>/*.ply");
  add_stages_option(cmd, a->stages, "stage parameters on top of the sweep file's own `stages:`",
                    "in the config hash");
  cmd->add_option("--shard", a->shard,
                  "run only shard I of N (0-based, e.g. 0/4) of the sweep's (patient, scenario) "
                  "groups; without it SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT when set. "
                  "`torsobench merge` joins the shards' run folders (docs/cluster.md)")
      ->check([](const std::string& text) {
        // A bad value is a usage error (exit 2), said as parse_shard says it.
        try {
          (void)scenarios::parse_shard(text);
          return std::string();
        } catch (const std::invalid_argument& e) {
          const std::string m = e.what();  // CLI11 names the option itself
          return m.rfind("--shard ", 0) == 0 ? m.substr(8) : m;
        }
      });
  return [a] { return run_sweep_command(*a); };
}

}  // namespace tb::app
