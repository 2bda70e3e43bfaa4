#include "reports/check.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include "pipeline/io/yaml_util.hpp"
#include "reports/results.hpp"

namespace tb::reports {
namespace {

namespace fs = std::filesystem;

struct Baseline {
  std::string sweep, config_hash, git_revision;
  std::vector<Tolerance> tolerances;
  std::map<std::string, std::map<std::string, std::string>> cells;  // key -> metric -> value
  std::vector<std::string> order;                                   // cell keys in file order
};

Baseline read_baseline(const fs::path& file) {
  const YAML::Node root = io::load_yaml_file(file);
  if (!root.IsMap()) throw io::DatasetError(file, "a baseline must be a YAML map");
  io::reject_unknown_keys(
      root, {"format", "sweep", "config_hash", "git_revision", "tolerances", "cells"}, file);
  const std::string format = io::as_string(io::require_key(root, "format", file), "format", file);
  if (format != "torsobench-baseline/1") {
    throw io::DatasetError(file, "format: '" + format + "' is not torsobench-baseline/1");
  }
  Baseline b;
  if (root["sweep"]) b.sweep = io::as_string(root["sweep"], "sweep", file);
  if (root["config_hash"]) b.config_hash = io::as_string(root["config_hash"], "config_hash", file);
  if (root["git_revision"])
    b.git_revision = io::as_string(root["git_revision"], "git_revision", file);
  const auto& columns = results_columns();
  const YAML::Node tol = io::require_key(root, "tolerances", file);
  if (!tol.IsMap()) throw io::DatasetError(file, "tolerances: must be a map METRIC: {...}");
  for (const auto& kv : tol) {
    Tolerance t;
    t.metric = kv.first.as<std::string>();
    const std::string ctx = "tolerances." + t.metric;
    if (std::find(columns.begin(), columns.end(), t.metric) == columns.end()) {
      throw io::DatasetError(file, ctx + ": not a results.csv column");
    }
    if (!kv.second.IsMap())
      throw io::DatasetError(file, ctx + ": must be {worse: higher|lower, tolerance: N}");
    io::reject_unknown_keys(kv.second, {"worse", "tolerance"}, file, ctx);
    const std::string worse =
        io::as_string(io::require_key(kv.second, "worse", file, ctx), ctx + ".worse", file);
    if (worse != "higher" && worse != "lower") {
      throw io::DatasetError(file, ctx + ".worse: '" + worse + "' is not higher or lower");
    }
    t.higher_is_worse = worse == "higher";
    t.tolerance = io::as_finite_double(io::require_key(kv.second, "tolerance", file, ctx),
                                       ctx + ".tolerance", file);
    if (t.tolerance < 0) throw io::DatasetError(file, ctx + ".tolerance: must be >= 0");
    b.tolerances.push_back(t);
  }
  const YAML::Node cells = io::require_key(root, "cells", file);
  if (!cells.IsMap())
    throw io::DatasetError(file, "cells: must be a map PATIENT/SCENARIO/METHOD: {...}");
  for (const auto& kv : cells) {
    const std::string key = kv.first.as<std::string>();
    if (!kv.second.IsMap()) throw io::DatasetError(file, "cells." + key + ": must be a map");
    auto& m = b.cells[key];
    b.order.push_back(key);
    for (const auto& mv : kv.second) {
      const std::string metric = mv.first.as<std::string>();
      if (!mv.second.IsNull() && !mv.second.IsScalar())
        throw io::DatasetError(file, "cells." + key + "." + metric + ": must be a value");
      m[metric] = mv.second.IsNull() ? "" : mv.second.as<std::string>();
    }
    if (!m.count("status")) throw io::DatasetError(file, "cells." + key + ": no status");
  }
  return b;
}

std::optional<double> as_number(const std::string& t) {
  if (t == "true") return 1.0;
  if (t == "false") return 0.0;
  double v = 0;
  if (t.empty() || !io::parse_number(t, v)) return std::nullopt;
  return v;
}

std::string findings_table(const std::vector<CheckFinding>& f) {
  std::vector<std::array<std::string, 7>> rows = {
      {"verdict", "cell", "metric", "baseline", "run", "change", "tolerance"}};
  for (const auto& x : f) {
    rows.push_back({x.regression ? "REGRESSION" : (x.note.empty() ? "improved" : "note"), x.cell,
                    x.metric, x.baseline, x.run,
                    x.note.empty() ? fmt::format("{:+.4g}", x.change) : x.note,
                    x.note.empty() ? fmt::format("{:g}", x.tolerance) : ""});
  }
  std::array<std::size_t, 7> w{};
  for (const auto& r : rows)
    for (std::size_t i = 0; i < r.size(); ++i) w[i] = std::max(w[i], r[i].size());
  std::string o;
  for (const auto& r : rows) {
    std::string line;
    for (std::size_t i = 0; i < r.size(); ++i) line += fmt::format("{:<{}}  ", r[i], w[i]);
    while (!line.empty() && line.back() == ' ') line.pop_back();
    o += line + "\n";
  }
  return o;
}

}  // namespace

std::vector<Tolerance> default_tolerances() {
  std::vector<Tolerance> t = {{"mean_ref_to_model_mm", true, 0.2},
                              {"mean_model_to_ref_mm", true, 0.2},
                              {"hausdorff_ref_to_model_mm", true, 2.0},
                              {"mean_model_to_ref_footprint_mm", true, 0.2},
                              {"fscore_5mm_pct", false, 1.0}};
  for (const char* s : {"wPC_F", "rPC_F", "rPC_R", "rPC_L"})
    t.push_back({std::string("jaccard_") + s, false, 0.02});
  for (const char* v : {"left", "frontal", "right"})
    t.push_back({std::string("pose_hit_") + v, false, 0.0});
  for (const char* v : {"left", "right"}) {
    t.push_back({std::string("rotation_error_") + v + "_deg", true, 0.5});
    t.push_back({std::string("translation_error_") + v + "_mm", true, 2.0});
  }
  return t;
}

namespace {

// Why a cell is hard (a pose missed, a lateral view beyond 2 deg / 10 mm), or empty.
std::string hard_reason(const ResultRow& r) {
  std::string why;
  for (const char* v : {"left", "frontal", "right"}) {
    if (r.text(std::string("pose_hit_") + v) == "false") why += fmt::format("; {} pose missed", v);
  }
  for (const char* v : {"left", "right"}) {
    const std::string s = v;
    const auto deg = r.number("rotation_error_" + s + "_deg");
    const auto mm = r.number("translation_error_" + s + "_mm");
    if (deg && mm && (*deg > 2.0 || *mm > 10.0))
      why += fmt::format("; {} view {:.2f} deg / {:.1f} mm", s, *deg, *mm);
  }
  return why.empty() ? why : why.substr(2);
}

}  // namespace

CheckOutcome check_run(const fs::path& run_dir, const fs::path& baseline_file) {
  const Baseline b = read_baseline(baseline_file);
  const std::vector<ResultRow> rows = read_results(run_dir / "results.csv");
  std::map<std::string, const ResultRow*> run;
  for (const auto& r : rows) run[r.key()] = &r;
  CheckOutcome out;
  if (!rows.empty() && !b.config_hash.empty() &&
      rows.front().text("config_hash") != b.config_hash) {
    out.warnings.push_back(fmt::format(
        "the run's configuration ({}) is not the baseline's ({}): the comparison shows what the "
        "change of configuration did",
        rows.front().text("config_hash"), b.config_hash));
  }
  for (const auto& key : b.order) {
    const auto& base = b.cells.at(key);
    if (base.count("hard")) ++out.hard_cells;
    const auto it = run.find(key);
    if (it == run.end()) {
      out.findings.push_back(
          {key, "cell", base.at("status"), "missing", 0, 0, true, "not in the run"});
      continue;
    }
    const ResultRow& r = *it->second;
    ++out.cells_compared;
    const std::string was = base.at("status"), now = r.text("status");
    if (was == "ok" && now != "ok") {
      out.findings.push_back(
          {key, "status", was, now, 0, 0, true, "newly failing: " + r.text("message")});
      continue;
    }
    if (was != "ok" && now == "ok") {
      out.findings.push_back({key, "status", was, now, 0, 0, false, "now finishes"});
    }
    if (now != "ok") continue;
    for (const Tolerance& t : b.tolerances) {
      const auto bv = base.count(t.metric) ? as_number(base.at(t.metric)) : std::nullopt;
      const auto rv = r.number(t.metric);
      if (!bv && !rv) continue;
      ++out.metrics_compared;
      if (bv && !rv) {
        out.findings.push_back(
            {key, t.metric, base.at(t.metric), "", 0, t.tolerance, true, "no value now"});
        continue;
      }
      if (!bv) continue;  // a value the baseline did not have: nothing to compare
      const double change = *rv - *bv;
      const double worse = t.higher_is_worse ? change : -change;
      if (worse > t.tolerance + 1e-12) {
        out.findings.push_back(
            {key, t.metric, base.at(t.metric), r.text(t.metric), change, t.tolerance, true, ""});
      } else if (-worse > t.tolerance + 1e-12) {
        out.findings.push_back(
            {key, t.metric, base.at(t.metric), r.text(t.metric), change, t.tolerance, false, ""});
      }
    }
  }
  for (const auto& [key, r] : run) {
    if (!b.cells.count(key)) {
      out.findings.push_back(
          {key, "cell", "", r->text("status"), 0, 0, false, "not in the baseline"});
    }
  }
  std::stable_sort(
      out.findings.begin(), out.findings.end(),
      [](const CheckFinding& a, const CheckFinding& c) { return a.regression > c.regression; });
  for (const auto& f : out.findings) {
    if (f.regression)
      ++out.regressions;
    else if (f.note.empty() || f.note == "now finishes")
      ++out.improvements;
  }
  for (auto& f : out.findings) {
    const auto it = b.cells.find(f.cell);
    if (it != b.cells.end() && it->second.count("hard")) f.cell += " (hard)";
  }
  out.table = findings_table(out.findings);
  return out;
}

int update_baseline(const fs::path& run_dir, const fs::path& baseline_file) {
  const std::vector<ResultRow> rows = read_results(run_dir / "results.csv");
  if (rows.empty()) throw std::runtime_error((run_dir / "results.csv").string() + ": no rows");
  std::vector<Tolerance> tolerances = default_tolerances();
  std::string sweep;
  if (fs::exists(baseline_file)) {
    const Baseline old = read_baseline(baseline_file);
    tolerances = old.tolerances;
    sweep = old.sweep;
  }
  const auto manifest = read_run_manifest(run_dir);
  if (manifest.count("sweep")) sweep = manifest.at("sweep");
  std::string o =
      "# The CI accuracy baseline: `torsobench check --run RUN --baseline THIS` fails when a cell\n"
      "# newly fails or goes missing, or a metric gets worse than below by more than its\n"
      "# tolerance. Rewrite it only on purpose: `torsobench check --run RUN --baseline THIS\n"
      "# --update` (docs/cli.md, \"Updating the baseline\"). A cell marked `hard` missed a\n"
      "# pose or has a lateral view beyond 2 deg / 10 mm: kept on purpose, gated all the same.\n"
      "format: torsobench-baseline/1\n";
  o += "sweep: " + io::yaml_quoted(sweep) + "\n";
  o += "config_hash: " + io::yaml_quoted(rows.front().text("config_hash")) + "\n";
  o += "git_revision: " + io::yaml_quoted(rows.front().text("git_revision")) + "\n";
  o += "tolerances:\n";
  for (const auto& t : tolerances) {
    o += fmt::format("  {}: {{worse: {}, tolerance: {}}}\n", t.metric,
                     t.higher_is_worse ? "higher" : "lower", io::shortest(t.tolerance));
  }
  o += "cells:\n";
  for (const auto& r : rows) {
    o += "  " + r.key() + ":\n    status: " + io::yaml_quoted(r.text("status")) + "\n";
    if (!r.text("message").empty())
      o += "    message: " + io::yaml_quoted(r.text("message")) + "\n";
    if (const std::string why = hard_reason(r); !why.empty())
      o += "    hard: " + io::yaml_quoted(why) + "\n";
    for (const auto& t : tolerances) {
      if (!r.text(t.metric).empty()) o += "    " + t.metric + ": " + r.text(t.metric) + "\n";
    }
  }
  io::write_text_file(baseline_file, o);
  return static_cast<int>(rows.size());
}

}  // namespace tb::reports
