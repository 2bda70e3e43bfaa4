#include "scenarios/basins_study.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <tuple>

#include "pipeline/io/hash.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "reports/basins_report.hpp"
#include "reports/csv.hpp"

namespace tb::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

const std::vector<std::string> kTrialColumns = {"pair",
                                                "method",
                                                "level",
                                                "level_deg",
                                                "level_mm",
                                                "draw",
                                                "start_rotation_deg",
                                                "start_translation_mm",
                                                "status",
                                                "reason",
                                                "iterations",
                                                "rotation_error_deg",
                                                "translation_error_mm",
                                                "success",
                                                "time_ms"};

std::string num(double v) {
  if (std::isnan(v)) return "";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return io::shortest(v);
}

reports::CsvRow trial_cells(const reg::BasinTrial& t) {
  return {t.pair,
          t.method,
          std::to_string(t.level),
          num(t.level_deg),
          num(t.level_mm),
          std::to_string(t.draw),
          num(t.start_rotation_deg),
          num(t.start_translation_mm),
          t.status,
          t.reason,
          std::to_string(t.iterations),
          num(t.rotation_error_deg),
          num(t.translation_error_mm),
          t.success ? "true" : "false",
          num(t.time_ms)};
}

double cell_number(const std::string& s) {
  if (s.empty()) return std::nan("");
  if (s == "inf") return INFINITY;
  double v = 0.0;
  return io::parse_number(s, v) ? v : std::nan("");
}

reg::BasinTrial trial_from(const reports::CsvRow& c) {
  reg::BasinTrial t;
  t.pair = c[0];
  t.method = c[1];
  t.level = std::stoi(c[2]);
  t.level_deg = cell_number(c[3]);
  t.level_mm = cell_number(c[4]);
  t.draw = std::stoi(c[5]);
  t.start_rotation_deg = cell_number(c[6]);
  t.start_translation_mm = cell_number(c[7]);
  t.status = c[8];
  t.reason = c[9];
  t.iterations = std::stoi(c[10]);
  t.rotation_error_deg = cell_number(c[11]);
  t.translation_error_mm = cell_number(c[12]);
  t.success = c[13] == "true";
  t.time_ms = cell_number(c[14]);
  return t;
}

std::string line(const reports::CsvRow& cells) {
  reports::CsvTable t;
  t.header = cells;
  return reports::to_csv(t);
}

// What decides the rows: the protocol, the methods' configuration and the pairs' names.
std::string protocol_text(const BasinStudyOptions& o, const std::vector<reg::RegistrationPair>& p) {
  std::string s = "format: torsobench-basins/1\nlevels_deg: [";
  for (std::size_t i = 0; i < o.protocol.rotation_deg.size(); ++i)
    s += (i ? ", " : "") + io::shortest(o.protocol.rotation_deg[i]);
  s += "]\ntranslations_mm: [";
  const auto mm = o.protocol.translations();
  for (std::size_t i = 0; i < mm.size(); ++i) s += (i ? ", " : "") + io::shortest(mm[i]);
  s += fmt::format("]\ndraws: {}\nseed: {}\nsuccess_rotation_deg: {}\nsuccess_translation_mm: {}\n",
                   o.protocol.draws, o.protocol.seed, io::shortest(o.protocol.success_rotation_deg),
                   io::shortest(o.protocol.success_translation_mm));
  s += "profile: " + o.profile + "\nmethods: [";
  for (std::size_t i = 0; i < o.methods.size(); ++i) s += (i ? ", " : "") + o.methods[i];
  s += "]\nmethod_params: [";
  for (std::size_t i = 0; i < o.configs.size(); ++i) {
    s += (i ? ", " : "") + std::string("{profile: ") + o.configs[i].profile;
    for (const auto& [k, v] : o.configs[i].overrides) s += ", " + k + ": " + io::shortest(v);
    s += "}";
  }
  s += "]\npairs_folder: " + io::yaml_quoted(fs::absolute(o.pairs).string()) + "\npairs: [";
  for (std::size_t i = 0; i < p.size(); ++i) s += (i ? ", " : "") + p[i].name;
  return s + "]\n";
}

using Key = std::tuple<std::string, std::string, int, int>;  // pair, method, level, draw
Key key_of(const reg::BasinTrial& t) { return {t.pair, t.method, t.level, t.draw}; }

}  // namespace

namespace {

std::vector<std::unique_ptr<reg::Method>> make_methods(const BasinStudyOptions& o) {
  if (o.methods.empty()) throw std::invalid_argument("--method: give at least one method");
  if (!o.configs.empty() && o.configs.size() != o.methods.size())
    throw std::invalid_argument("basins: one method configuration per method");
  std::vector<std::unique_ptr<reg::Method>> methods;
  for (std::size_t i = 0; i < o.methods.size(); ++i) {
    reg::MethodConfig c;
    c.profile = o.profile;
    if (!o.configs.empty()) c = o.configs[i];
    try {
      methods.push_back(reg::make_method(o.methods[i], c));
    } catch (const std::exception& e) {
      throw std::invalid_argument("--method " + o.methods[i] + ": " + e.what());
    }
  }
  return methods;
}

// The runs a resumed study keeps (a torn last row dropped); refuses another protocol's file.
std::map<Key, reg::BasinTrial> resumed_trials(const BasinStudyOptions& o, const std::string& text) {
  const fs::path csv = o.out / "basins.csv", manifest = o.out / "basins.yaml";
  std::map<Key, reg::BasinTrial> done;
  if (!fs::exists(csv)) return done;
  if (!o.resume && !o.fresh)
    throw std::invalid_argument(csv.string() +
                                " exists: pass --resume to compute only the missing runs, or "
                                "--fresh to start over");
  if (!o.resume) return done;
  if (!fs::exists(manifest) || io::read_text_file(manifest) != text)
    throw std::invalid_argument(manifest.string() +
                                ": made with another protocol, methods or pairs: resume it "
                                "with the same options, or pass --fresh");
  std::string body = io::read_text_file(csv);
  if (!body.empty() && body.back() != '\n') body.erase(body.find_last_of('\n') + 1);  // torn
  for (const auto& row : reports::parse_csv(body, csv.string()).rows) {
    const reg::BasinTrial t = trial_from(row);
    done.emplace(key_of(t), t);
  }
  return done;
}

void write_trials(const fs::path& csv, const std::vector<reg::BasinTrial>& trials) {
  reports::CsvTable t;
  t.header = kTrialColumns;
  for (const auto& trial : trials) t.rows.push_back(trial_cells(trial));
  reports::write_csv(csv, t);
}

// Every missing run, `jobs` workers taking pairs in turn, each row appended to `csv` and
// flushed as it finishes. The counts per method go to `out`.
std::vector<reg::BasinTrial> run_missing(const BasinStudyOptions& o,
                                         const std::vector<reg::RegistrationPair>& pairs,
                                         const std::vector<std::unique_ptr<reg::Method>>& methods,
                                         const std::map<Key, reg::BasinTrial>& done,
                                         BasinStudyOutcome& out) {
  const fs::path csv = o.out / "basins.csv";
  std::ofstream append(csv, std::ios::binary | std::ios::app);
  const int levels = static_cast<int>(o.protocol.rotation_deg.size());
  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::vector<reg::BasinTrial> computed;
  const auto run_pair = [&](const reg::RegistrationPair& pair) {
    for (int l = 0; l < levels; ++l)
      for (int d = 0; d < o.protocol.draws; ++d)
        for (std::size_t m = 0; m < methods.size(); ++m) {
          if (done.count({pair.name, o.methods[m], l, d})) continue;
          const reg::BasinTrial t =
              reg::run_basin_trial(pair, o.methods[m], *methods[m], o.protocol, l, d);
          std::lock_guard<std::mutex> lock(mutex);
          append << line(trial_cells(t));
          append.flush();
          if (!append) throw std::runtime_error(csv.string() + ": cannot append a row");
          out.method_seconds[m] += t.time_ms / 1000.0;
          ++out.method_trials[m];
          computed.push_back(t);
        }
    if (!o.on_log) return;
    std::lock_guard<std::mutex> lock(mutex);
    o.on_log(fmt::format("{}: {} runs", pair.name,
                         levels * o.protocol.draws * static_cast<int>(methods.size())));
  };
  std::exception_ptr error;
  std::vector<std::thread> threads;
  for (int j = 0; j < std::max(1, o.jobs); ++j)
    threads.emplace_back([&] {
      omp_set_num_threads(1);  // each registration single-threaded; the pairs share the cores
      try {
        for (std::size_t p; (p = next++) < pairs.size();) run_pair(pairs[p]);
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!error) error = std::current_exception();
        next = pairs.size();
      }
    });
  for (auto& t : threads) t.join();
  if (error) std::rethrow_exception(error);
  return computed;
}

void write_summaries(const BasinStudyOptions& o, const BasinStudyOutcome& out) {
  reports::CsvTable summary;
  summary.header = {"method",
                    "level",
                    "level_deg",
                    "level_mm",
                    "runs",
                    "successes",
                    "success_rate",
                    "success_low",
                    "success_high",
                    "rotation_q50_deg",
                    "rotation_q75_deg",
                    "rotation_q95_deg",
                    "translation_q50_mm",
                    "translation_q75_mm",
                    "translation_q95_mm",
                    "median_iterations",
                    "median_time_ms"};
  for (const auto& c : out.cells)
    summary.rows.push_back({c.method, std::to_string(c.level), num(c.level_deg), num(c.level_mm),
                            std::to_string(c.runs), std::to_string(c.successes),
                            num(c.success_rate), num(c.success_low), num(c.success_high),
                            num(c.rotation_q50), num(c.rotation_q75), num(c.rotation_q95),
                            num(c.translation_q50), num(c.translation_q75), num(c.translation_q95),
                            num(c.median_iterations), num(c.median_time_ms)});
  reports::write_csv(o.out / "basins_summary.csv", summary);
  reports::CsvTable radius;
  radius.header = {"method", "basin_radius_deg", "runs"};
  for (std::size_t m = 0; m < o.methods.size(); ++m) {
    int n = 0;
    for (const auto& c : out.cells)
      if (c.method == o.methods[m]) n += c.runs;
    radius.rows.push_back({o.methods[m], num(out.radii[m]), std::to_string(n)});
  }
  reports::write_csv(o.out / "basins_radius.csv", radius);
}

}  // namespace

BasinStudyOutcome run_basin_study(const BasinStudyOptions& o) {
  const auto t0 = Clock::now();
  o.protocol.validate();
  const std::vector<std::unique_ptr<reg::Method>> methods = make_methods(o);
  const std::vector<reg::RegistrationPair> pairs = reg::read_pairs(o.pairs);
  for (const auto& p : pairs)
    if (!p.T_true)
      throw std::invalid_argument((o.pairs / p.name / "T_true.txt").string() +
                                  ": missing: the protocol starts from the true motion");
  fs::create_directories(o.out);
  const std::string text = protocol_text(o, pairs);
  std::map<Key, reg::BasinTrial> done = resumed_trials(o, text);
  io::write_text_file(o.out / "basins.yaml", text);
  std::vector<reg::BasinTrial> kept;
  for (const auto& [k, t] : done) kept.push_back(t);
  write_trials(o.out / "basins.csv", kept);  // a clean file of the kept rows, then appended to

  BasinStudyOutcome out;
  out.pairs = static_cast<int>(pairs.size());
  out.resumed = static_cast<int>(done.size());
  out.method_seconds.assign(o.methods.size(), 0.0);
  out.method_trials.assign(o.methods.size(), 0);
  out.trials = out.pairs * static_cast<int>(o.protocol.rotation_deg.size()) * o.protocol.draws *
               static_cast<int>(o.methods.size());
  const std::vector<reg::BasinTrial> computed = run_missing(o, pairs, methods, done, out);
  out.computed = static_cast<int>(computed.size());

  // The canonical order (pair, method as given, level, draw): the same options give the same
  // file whatever the workers' order, timings aside.
  for (const auto& t : computed) done.emplace(key_of(t), t);
  std::map<std::string, std::size_t> rank;
  for (std::size_t m = 0; m < o.methods.size(); ++m) rank.emplace(o.methods[m], m);
  std::vector<reg::BasinTrial> all;
  for (const auto& [k, t] : done) all.push_back(t);
  std::sort(all.begin(), all.end(), [&](const reg::BasinTrial& a, const reg::BasinTrial& b) {
    return std::make_tuple(a.pair, rank[a.method], a.level, a.draw) <
           std::make_tuple(b.pair, rank[b.method], b.level, b.draw);
  });
  write_trials(o.out / "basins.csv", all);
  out.cells = reg::summarize_basins(all, o.methods, o.protocol);
  out.radii = reg::basin_radii(out.cells, o.methods, o.protocol);
  write_summaries(o, out);
  out.figures = reports::write_basins_report(o.out);
  out.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return out;
}

}  // namespace tb::sweep
