// `export-pairs` and `bench-pairs`: the fine registration's inputs of a dataset as files, and every
// method timed on them side by side. scripts/bench-peers.sh runs Open3D on the same files
// (docs/registration_core.md, "Peer benchmark").
#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>

#include "commands.hpp"
#include "eval/nearest.hpp"
#include "eval/transform_error.hpp"
#include "method_config.hpp"
#include "options.hpp"
#include "patient_loop.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/registration/pair_files.hpp"
#include "reports/csv.hpp"
#include "scenarios/basins_study.hpp"
#include "scenarios/scenario.hpp"

namespace tb::app {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

// ---- export-pairs ----

struct ExportArgs {
  std::string dataset, out, scenario_dir, stages;
  std::vector<std::string> scenarios = {"S1", "S2", "S3"}, patients;
};

int run_export(const ExportArgs& a) {
  const fs::path out(a.out);
  const model::ReconstructOptions options =
      a.stages.empty() ? model::ReconstructOptions{} : model::load_stages_file(a.stages);
  const fs::path scenario_dir =
      a.scenario_dir.empty() ? scenarios::default_scenario_dir() : fs::path(a.scenario_dir);
  std::vector<scenarios::Scenario> scs;
  for (const auto& s : a.scenarios)
    scs.push_back(scenarios::load_scenario(scenarios::scenario_file(s, scenario_dir)));
  int pairs = 0, failed = 0;
  for (const auto& id : dataset_patients(a.dataset, a.patients)) {
    // A broken patient is reported and skipped; the others are exported.
    std::optional<io::Patient> opened;
    try {
      opened.emplace(io::Patient::open(a.dataset, id));
    } catch (const std::exception& e) {
      fmt::print("{}: failed: {}\n", id, e.what());
      ++failed;
      continue;
    }
    const io::Patient& patient = *opened;
    for (const auto& sc : scs) {
      model::Reconstruction r;
      try {
        r = model::prepare_views(patient, sc, options);
      } catch (const std::exception& e) {
        r.status = "failed";
        r.message = e.what();
      }
      if (r.status != "ok") {
        fmt::print("{} {}: {}: {}\n", id, sc.name, r.status, r.message);
        ++failed;
        continue;
      }
      const auto pre =
          reg::choose_pre_alignments(r.views[0].rpc, r.views[2].rpc, r.views[1].rpc,
                                     model::pre_rotations(r, options.coarse), options.coarse.sides);
      const auto truth = model::true_lateral_motions(patient, r);
      for (const std::size_t k : {std::size_t{0}, std::size_t{2}}) {
        const cloud::ViewCloud& lateral = r.views[k].rpc;
        const reg::CoarseStart c =
            reg::coarse_register(lateral, r.views[1].rpc, options.coarse, pre[k / 2]);
        const std::string name = fmt::format("{}_{}_{}", id, sc.name, k == 0 ? "L" : "R");
        if (!c.ok) {
          fmt::print("{}: {}\n", name, c.registration.fine.message);
          ++failed;
          continue;
        }
        const fs::path dir = out / name;
        fs::create_directories(dir);
        reg::write_pair_cloud(dir / "source.ply", lateral);
        reg::write_pair_cloud(dir / "target.ply", c.half);
        io::write_transform_txt(dir / "T_init.txt", c.T_coarse);
        if (truth[k / 2]) io::write_transform_txt(dir / "T_true.txt", *truth[k / 2]);
        std::string y = fmt::format(
            "# One fine registration's inputs (torsobench export-pairs): source.ply (the lateral "
            "rPC),\n# target.ply (the frontal half it faces), T_init.txt (after the coarse "
            "stage), T_true.txt.\npatient: {}\nscenario: {}\nview: {}\nlateral_frame: {}\n"
            "frontal_frame: {}\n",
            id, sc.name, k == 0 ? "L" : "R", r.views[k].depth_frame_id, r.views[1].depth_frame_id);
        if (lateral.has_grid()) y += "source_grid: " + reg::pair_grid_yaml(lateral.grid) + "\n";
        if (c.half.has_grid()) y += "target_grid: " + reg::pair_grid_yaml(c.half.grid) + "\n";
        io::write_text_file(dir / "pair.yaml", y);
        ++pairs;
      }
    }
  }
  fmt::print("wrote {} pairs into {}{}\n", pairs, out.string(),
             failed ? fmt::format(" ({} failed, above)", failed) : "");
  return failed ? 1 : 0;
}

// ---- bench-pairs ----

struct BenchArgs {
  std::string pairs, out, profile = "default";
  std::vector<std::string> methods, params;
  int repeats = 3, threads = 1, first_repeat = 0;
};

std::string num(double v) { return std::isfinite(v) ? io::shortest(v) : ""; }

volatile float sink = 0.0f;

int run_bench(const BenchArgs& a) {
  const reg::MethodConfig config = method_config(a.profile, a.params);
  struct Entry {
    std::string name;
    std::unique_ptr<reg::Method> method;
    int stride = 1;
  };
  std::vector<Entry> methods;
  for (const auto& name : a.methods) {
    const reg::MethodConfig c = config_for(name, config);
    const reg::Params resolved(reg::method_info(name).params, c);
    const auto& v = resolved.values();
    const int stride = v.count("source_stride") ? static_cast<int>(v.at("source_stride")) : 1;
    methods.push_back({name, reg::make_method(name, c), stride});
  }
  require_params_taken(a.methods, config);
  const std::vector<reg::RegistrationPair> pairs = reg::read_pairs(a.pairs);
  omp_set_num_threads(a.threads);
  reports::CsvTable t;
  t.header = {"pair",
              "method",
              "repeat",
              "time_ms",
              "iterations",
              "reason",
              "cap_hit",
              "status",
              "rotation_error_deg",
              "translation_error_mm",
              "source_used",
              "target_points",
              "knn_build_ms",
              "knn_query_ms",
              "knn_bound_ms"};
  for (int rep = a.first_repeat; rep < a.first_repeat + a.repeats; ++rep) {
    for (const reg::RegistrationPair& p : pairs) {
      // The kNN lower bound's parts, measured beside the methods: a tree over the target, and
      // one nearest-neighbour query per sampled source point (moved by the initial guess).
      const auto tb = Clock::now();
      const eval::NearestNeighbors nn(p.target.points);
      const double build_ms = ms_since(tb);
      std::vector<double> query_ms;
      for (const Entry& m : methods) {
        std::vector<Eigen::Vector3f> q;
        const Eigen::Matrix3f R = p.T_init.topLeftCorner<3, 3>().cast<float>();
        const Eigen::Vector3f tr = p.T_init.topRightCorner<3, 1>().cast<float>();
        for (std::size_t i = 0; i < p.source.size(); i += static_cast<std::size_t>(m.stride))
          q.push_back(R * p.source.points[i] + tr);
        const auto tq = Clock::now();
        float d2 = 0.0f, sum = 0.0f;
        for (const auto& x : q) {
          nn.nearest(x, d2);
          sum += d2;
        }
        query_ms.push_back(ms_since(tq));
        sink = sum;  // keeps the queries from being optimised away
      }
      // The methods in a rotated order each repeat, so that none always runs first.
      for (std::size_t j = 0; j < methods.size(); ++j) {
        const std::size_t mi = (j + static_cast<std::size_t>(rep)) % methods.size();
        const Entry& m = methods[mi];
        const reg::RegistrationResult r = m.method->align(p.source, p.target, p.T_init);
        std::string rot, trans;
        if (p.T_true && r.ok()) {
          const eval::TransformError e = eval::transform_error_at(
              r.T_target_source, *p.T_true, p.source.centroid().cast<double>());
          rot = num(e.rotation_deg);
          trans = num(e.translation_mm);
        }
        const std::size_t used = (p.source.size() + static_cast<std::size_t>(m.stride) - 1) /
                                 static_cast<std::size_t>(m.stride);
        t.rows.push_back(
            {p.name, m.name, std::to_string(rep), num(r.time_ms), std::to_string(r.iterations),
             r.reason, r.iteration_cap_hit ? "true" : "false", r.status, rot, trans,
             std::to_string(used), std::to_string(p.target.size()), num(build_ms),
             num(query_ms[mi]), num(build_ms + std::max(1, r.iterations) * query_ms[mi])});
      }
    }
    fmt::print("repeat {}: {} pairs x {} methods\n", rep, pairs.size(), methods.size());
  }
  reports::write_csv(a.out, t);
  fmt::print("wrote {}\n", a.out);
  return 0;
}

// ---- basins ----

struct BasinArgs {
  std::string pairs, dataset, out, profile = "default", levels = "0,2.5,5,10,15,20,30,45",
                                   translations;
  std::vector<std::string> methods, params;
  int draws = 16, jobs = 2;
  std::uint64_t seed = 1;
  bool resume = false, fresh = false;
};

// "0,2.5,5" as numbers; a cell that is not one is an error naming the option.
std::vector<double> number_list(const std::string& text, const std::string& option) {
  std::vector<double> out;
  std::size_t start = 0;
  while (start <= text.size() && !text.empty()) {
    const std::size_t comma = std::min(text.find(',', start), text.size());
    const std::string cell = text.substr(start, comma - start);
    double v = 0.0;
    if (!io::parse_number(cell, v))
      throw std::invalid_argument(option + " '" + text + "': '" + cell + "' is not a number");
    out.push_back(v);
    start = comma + 1;
  }
  return out;
}

int run_basins(const BasinArgs& a) {
  sweep::BasinStudyOptions o;
  o.out = a.out;
  o.methods = a.methods;
  o.profile = a.profile;
  const reg::MethodConfig config = method_config(a.profile, a.params);
  for (const auto& m : a.methods) {
    (void)reg::method_info(m);  // an unknown method is named before any parameter
    o.configs.push_back(config_for(m, config));
  }
  require_params_taken(a.methods, config);
  o.protocol.rotation_deg = number_list(a.levels, "--levels");
  o.protocol.translation_mm = number_list(a.translations, "--translations");
  o.protocol.draws = a.draws;
  o.protocol.seed = a.seed;
  o.protocol.validate();  // before any export
  o.jobs = a.jobs;
  o.resume = a.resume;
  o.fresh = a.fresh;
  o.on_log = [](const std::string& l) { fmt::print("{}\n", l); };
  if (a.pairs.empty() == a.dataset.empty())
    throw std::invalid_argument("basins: give either --pairs (export-pairs folders) or --dataset");
  if (!a.dataset.empty()) {
    // The dataset's pairs (S1-S3, both sides) into OUT/pairs, as export-pairs writes them.
    o.pairs = fs::path(a.out) / "pairs";
    if (!(a.resume && fs::is_directory(o.pairs))) {
      fs::remove_all(o.pairs);
      ExportArgs e;
      e.dataset = a.dataset;
      e.out = o.pairs.string();
      run_export(e);  // a pair that cannot be made is printed and left out
    }
  } else {
    o.pairs = a.pairs;
  }
  const sweep::BasinStudyOutcome r = sweep::run_basin_study(o);
  fmt::print(
      "wrote {}/basins.csv ({} runs: {} computed, {} resumed; {} pairs), basins.md and {} "
      "figures in {:.1f} s\n",
      a.out, r.trials, r.computed, r.resumed, r.pairs, r.figures, r.seconds);
  for (std::size_t m = 0; m < o.methods.size(); ++m) {
    const double per_s = r.method_seconds[m] > 0 ? r.method_trials[m] / r.method_seconds[m] : 0.0;
    fmt::print(
        "  {:<16} basin radius {:>5}  ({} runs computed, {:.1f} registrations/s on one core)\n",
        o.methods[m], r.radii[m] < 0 ? std::string("none") : io::shortest(r.radii[m]) + "°",
        r.method_trials[m], per_s);
  }
  if (r.computed > 0 && r.seconds > 0)
    fmt::print("  throughput: {:.1f} registrations/s on {} worker(s)\n", r.computed / r.seconds,
               o.jobs);
  return 0;
}

}  // namespace

Runner add_basins_command(CLI::App& app) {
  auto a = std::make_shared<BasinArgs>();
  auto* cmd = app.add_subcommand(
      "basins",
      "The convergence-basin protocol: every method started from the true motion composed with "
      "perturbations of growing size, N seeded draws a level, success within 2 deg / 10 mm with "
      "Wilson's interval, error quantiles and the basin radius (docs/basins.md)");
  cmd->add_option("--pairs", a->pairs, "folder written by export-pairs");
  cmd->add_option("--dataset", a->dataset, "a dataset: its S1-S3 pairs are exported to OUT/pairs");
  add_method_options(cmd, a->methods, a->profile, a->params,
                     "method (repeatable; any of `torsobench methods`)", true);
  cmd->add_option("--levels", a->levels,
                  "rotation magnitudes in degrees, ascending, comma-separated")
      ->capture_default_str();
  cmd->add_option("--translations", a->translations,
                  "translation magnitudes in mm, one per level (default: 50 mm x level / the "
                  "largest level)");
  cmd->add_option("--draws", a->draws, "draws per level")->capture_default_str();
  cmd->add_option("--seed", a->seed, "seed of the perturbations")->capture_default_str();
  cmd->add_option("--jobs", a->jobs, "pairs registered in parallel (each run single-threaded)")
      ->capture_default_str()
      ->check(CLI::Range(1, 64));
  auto* resume = cmd->add_flag("--resume", a->resume,
                               "keep the finished runs of OUT/basins.csv, compute the rest");
  cmd->add_flag("--fresh", a->fresh, "replace an existing OUT/basins.csv")->excludes(resume);
  cmd->add_option("--out", a->out, "output folder (created)")->required();
  return [a] { return run_basins(*a); };
}

Runner add_export_pairs_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand(
      "export-pairs",
      "Write each lateral view's fine-registration inputs (the lateral rPC, the frontal half it "
      "faces, the initial guess after the coarse stage, the true motion) as files, one folder per "
      "pair, for `bench-pairs` and peer libraries");
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--scenario", a->scenarios, "scenario (repeatable)")->capture_default_str();
  cmd->add_option("--scenario-dir", a->scenario_dir,
                  "folder of the scenario files (default: the repository's scenarios/)");
  cmd->add_option("--patient", a->patients, "patient id (repeatable; default: every patient)");
  add_stages_option(cmd, a->stages, "the stages' parameters");
  cmd->add_option("--out", a->out, "output folder (created)")->required();
  return [a] { return run_export(*a); };
}

Runner add_bench_pairs_command(CLI::App& app) {
  auto a = std::make_shared<BenchArgs>();
  auto* cmd = app.add_subcommand(
      "bench-pairs",
      "Time registration methods side by side on exported pairs (`export-pairs`): each repeat "
      "runs every method on every pair, in a rotated order; one CSV row per run, with the errors "
      "against the true motion and the kNN lower bound");
  cmd->add_option("--pairs", a->pairs, "folder written by export-pairs")->required();
  add_method_options(cmd, a->methods, a->profile, a->params,
                     "method (repeatable; any of `torsobench methods`)", true);
  cmd->add_option("--repeats", a->repeats, "repeats")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--first-repeat", a->first_repeat,
                  "index of the first repeat (a CSV column; it also rotates the methods' order), "
                  "for runs alternated with another program")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--threads", a->threads, "OpenMP threads of every method")
      ->capture_default_str()
      ->check(CLI::Range(1, 256));
  cmd->add_option("--out", a->out, "CSV file to write")->required();
  return [a] { return run_bench(*a); };
}

}  // namespace tb::app
