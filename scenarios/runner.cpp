#include "scenarios/runner.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/reference_eval.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/registration/method.hpp"
#include "reports/consensus.hpp"
#include "reports/results.hpp"
#include "scenarios/cell_columns.hpp"
#include "scenarios/patient_context.hpp"
#include "scenarios/run_folder.hpp"

namespace tb::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using detail::PatientContext;
using detail::RunLock;
using reports::ResultRow;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

class Runner {
 public:
  explicit Runner(const SweepOptions& o) : o_(o), c_(o.config) {}

  SweepOutcome run();

 private:
  void log(const std::string& line);
  void plan();
  void open_results();
  void worker();
  void interleave_patients();
  void run_group(const std::string& patient, std::size_t scenario,
                 const std::vector<std::size_t>& methods);
  std::shared_ptr<PatientContext> context(const std::string& patient);
  void release(const std::string& patient);
  void check_free_space() const;
  void stop_on_write_error(const std::string& error);
  void finish(ResultRow row, double seconds);
  ResultRow row_for(const std::string& patient, std::size_t scenario, std::size_t method) const;

  const SweepOptions& o_;
  const scenarios::SweepConfig& c_;
  std::vector<std::string> patients_;
  std::vector<reg::MethodConfig> method_configs_;
  std::string hash_, revision_;
  std::unique_ptr<RunLock> lock_;
  std::atomic<bool> stopping_{false};  // an append failed: no more groups, no more rows
  std::string write_error_;
  fs::path results_file_;
  std::set<std::string> done_keys_;
  struct Group {
    std::string patient;
    std::size_t scenario;
    std::vector<std::size_t> methods;
  };
  std::deque<Group> queue_;
  std::vector<Group> planned_groups_;  // this run's (or shard's) groups, every method, sweep order
  std::vector<std::string> planned_;   // their cells' keys, in sweep order
  std::map<std::string, std::shared_ptr<PatientContext>> contexts_;
  std::mutex queue_mutex_, context_mutex_, out_mutex_, log_mutex_;
  std::ofstream results_, log_;
  SweepOutcome outcome_;
  int done_ = 0;
  Clock::time_point start_;
};

void Runner::log(const std::string& line) {
  std::lock_guard<std::mutex> lock(log_mutex_);
  const std::string l = detail::now_text() + " " + line;
  if (log_) {
    log_ << l << "\n";
    log_.flush();
  }
  if (o_.on_log) o_.on_log(line);
}

void Runner::check_free_space() const {
  int pixels = 640 * 480;
  if (!patients_.empty()) {
    try {  // a patient's broken calibration is its own failed rows later, not this check's
      const io::Calibration cal =
          io::read_calibration(io::PatientPaths(o_.dataset / patients_.front()).calibration_yaml);
      pixels = cal.depth.width * cal.depth.height;
    } catch (const io::DatasetError&) {
    }
  }
  const auto cells = static_cast<int>(c_.scenarios.size() * c_.methods.size());
  const std::uintmax_t need = estimated_patient_bytes(cells, o_.save_models, pixels);
  detail::require_free_space(o_.out, need, o_.save_models, o_.free_space);
}

void Runner::plan() {
  const io::DatasetInfo info = io::read_dataset_info(o_.dataset);
  if (c_.patients.empty()) {
    patients_ = info.patients;
  } else {
    for (const auto& id : c_.patients) {
      if (std::find(info.patients.begin(), info.patients.end(), id) == info.patients.end()) {
        throw std::invalid_argument(c_.file.string() + ": patients: '" + id +
                                    "' is not a patient of " +
                                    (o_.dataset / "dataset.yaml").string());
      }
    }
    patients_ = c_.patients;
  }
  // Every method and parameter is checked before any work.
  for (const auto& m : c_.methods) {
    reg::MethodConfig mc;
    mc.profile = c_.profile;
    for (const auto& [k, v] : c_.overrides_for(m)) mc.overrides[k] = v;
    const double half_cap = c_.cell_time_cap_s / 2.0;
    const auto it = mc.overrides.find("time_cap_s");
    mc.overrides["time_cap_s"] =
        it == mc.overrides.end() ? half_cap : std::min(it->second, half_cap);
    try {
      (void)reg::make_method(m, mc);
    } catch (const std::exception& e) {
      throw std::invalid_argument(c_.file.string() + ": methods: " + e.what());
    }
    method_configs_.push_back(mc);
  }
  // The groups in sweep order, and this shard's share of them (all of them unsharded).
  std::vector<std::string> group_patients;
  for (const auto& p : patients_)
    for (std::size_t s = 0; s < c_.scenarios.size(); ++s) group_patients.push_back(p);
  const scenarios::Shard shard = o_.shard.value_or(scenarios::Shard{});
  const std::vector<int> assigned = scenarios::assign_shards(group_patients, shard.count);
  std::size_t g = 0;
  for (const auto& p : patients_) {
    for (std::size_t s = 0; s < c_.scenarios.size(); ++s) {
      if (assigned[g++] != shard.index) continue;
      Group group{p, s, {}};
      for (std::size_t m = 0; m < c_.methods.size(); ++m) {
        group.methods.push_back(m);
        planned_.push_back(p + "/" + c_.scenarios[s].name + "/" + c_.methods[m]);
      }
      planned_groups_.push_back(std::move(group));
    }
  }
}

void Runner::open_results() {
  fs::create_directories(o_.out);
  lock_ = std::make_unique<RunLock>(o_.out);
  check_free_space();
  results_file_ = o_.out / "results.csv";
  std::vector<ResultRow> kept;
  if (fs::exists(results_file_)) {
    if (!o_.resume && !o_.fresh) {
      throw std::invalid_argument(results_file_.string() +
                                  " exists: pass --resume to compute only the missing cells, or "
                                  "--fresh to start over");
    }
    if (o_.resume) {
      std::ifstream manifest(o_.out / "run.yaml");
      std::string shard_then = "none";
      for (std::string line; std::getline(manifest, line);) {
        const std::string here = io::yaml_quoted(fs::absolute(o_.dataset).string());
        if (line.rfind("dataset: ", 0) == 0 && line.substr(9) != here) {
          throw std::invalid_argument((o_.out / "run.yaml").string() + ": this run is of dataset " +
                                      line.substr(9) + ", not " + here +
                                      ": resume it with its own dataset, or pass --fresh");
        }
        if (line.rfind("shard: ", 0) == 0) shard_then = line.substr(7);
      }
      // Another shard's rows are not this one's to keep or drop.
      const std::string shard_now = o_.shard ? o_.shard->text() : "none";
      if (shard_then != shard_now) {
        throw std::invalid_argument((o_.out / "run.yaml").string() + ": this run is shard " +
                                    shard_then + ", not " + shard_now +
                                    ": resume it with its own --shard, or pass --fresh");
      }
      const std::set<std::string> planned(planned_.begin(), planned_.end());
      for (auto& row : reports::read_results(results_file_, true)) {
        if (row.text("config_hash") != hash_) {
          throw std::invalid_argument(results_file_.string() + ": made with configuration " +
                                      row.text("config_hash") + ", this sweep's is " + hash_ +
                                      " (" + c_.file.string() +
                                      "): resume it with the same sweep, or pass --fresh");
        }
        if (planned.count(row.key()) && done_keys_.insert(row.key()).second) {
          kept.push_back(std::move(row));
        }
      }
    }
  }
  // Start from a clean file holding the kept rows (a torn last line is gone), then append.
  reports::write_results(results_file_, kept);
  results_.open(results_file_, std::ios::binary | std::ios::app);
  if (!results_) throw std::runtime_error(results_file_.string() + ": cannot append");
  for (const auto& r : kept) {
    if (r.text("status") != "ok") ++outcome_.failed;
  }
  outcome_.resumed = static_cast<int>(kept.size());
}

std::shared_ptr<PatientContext> Runner::context(const std::string& patient) {
  std::shared_ptr<PatientContext> c;
  {
    std::lock_guard<std::mutex> lock(context_mutex_);
    c = contexts_.at(patient);
  }
  std::lock_guard<std::mutex> lock(c->mutex);
  if (!c->ready) {
    const auto t = Clock::now();
    try {
      detail::fill_patient(*c, o_.dataset, patient, o_.config.stages, c_.mesh);
    } catch (const std::exception& e) {
      c->error = one_line(e.what());
      // Only the site survives: the report reads an empty footage_frames as "the patient's
      // shared work failed", and half-filled patient columns would read as results.
      ResultRow base;
      base.set("site", c->base.text("site"));
      c->base = base;
    }
    c->ready = true;
    log(fmt::format("{}: patient prepared in {:.1f} s{}", patient, ms_since(t) / 1000.0,
                    c->error.empty() ? "" : " -- FAILED: " + c->error));
  }
  return c;
}

void Runner::release(const std::string& patient) {
  std::lock_guard<std::mutex> lock(context_mutex_);
  auto it = contexts_.find(patient);
  if (it != contexts_.end() && --it->second->groups_left == 0) contexts_.erase(it);
}

ResultRow Runner::row_for(const std::string& patient, std::size_t scenario,
                          std::size_t method) const {
  ResultRow row;
  row.set("patient", patient);
  row.set("scenario", c_.scenarios[scenario].name);
  row.set("method", c_.methods[method]);
  row.set("status", std::string("ok"));
  row.set("profile", c_.profile);
  row.set("schema_version", std::to_string(reports::kResultsSchemaVersion));
  row.set("git_revision", revision_);
  row.set("config_hash", hash_);
  return row;
}

void Runner::stop_on_write_error(const std::string& error) {
  std::lock_guard<std::mutex> lock(out_mutex_);
  if (stopping_) return;
  write_error_ = error;
  stopping_ = true;
  log(write_error_);
}

void Runner::finish(ResultRow row, double seconds) {
  std::lock_guard<std::mutex> lock(out_mutex_);
  if (stopping_) return;
  errno = 0;
  results_ << reports::results_line(row);
  results_.flush();
  if (!results_) {
    // A row that did not reach the disk (full, or an I/O error) is not finished: the sweep
    // stops here, and --resume continues it once the disk has room (a torn line is dropped).
    const int err = errno != 0 ? errno : EIO;
    write_error_ = results_file_.string() + ": cannot append the row of " + row.key() + ": " +
                   std::strerror(err) + "; the sweep stopped, the rows before it are kept (" +
                   "run it again with --resume)";
    stopping_ = true;
    log(write_error_);
    return;
  }
  ++done_;
  ++outcome_.computed;
  const std::string status = row.text("status");
  if (status != "ok") ++outcome_.failed;
  log(fmt::format("[{}/{}] {} {} ({:.1f} s){}", done_ + outcome_.resumed, outcome_.cells, row.key(),
                  status, seconds, status == "ok" ? "" : ": " + row.text("message")));
  if (o_.on_progress) {
    Progress p;
    p.done = done_ + outcome_.resumed;
    p.total = outcome_.cells;
    p.cell = row.key();
    p.status = status;
    p.cell_seconds = seconds;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start_).count();
    const int left = outcome_.cells - p.done;
    p.eta_seconds = done_ > 0 ? elapsed / done_ * left : -1.0;
    o_.on_progress(p);
  }
}

void Runner::run_group(const std::string& patient, std::size_t scenario,
                       const std::vector<std::size_t>& methods) {
  const auto t_group = Clock::now();
  const std::shared_ptr<PatientContext> ctx = context(patient);
  auto fail_all = [&](const std::string& message, const std::vector<std::size_t>& which) {
    for (const std::size_t m : which) {
      ResultRow row = ctx->base;
      const ResultRow id = row_for(patient, scenario, m);
      for (const char* k : {"patient", "scenario", "method", "profile", "schema_version",
                            "git_revision", "config_hash"})
        row.set(k, id.text(k));
      row.set("status", std::string("failed"));
      row.set("message", one_line(message));
      finish(std::move(row), ms_since(t_group) / 1000.0);
    }
  };
  if (!ctx->error.empty()) {
    fail_all(ctx->error, methods);
    return;
  }
  const io::Patient& p = *ctx->patient;
  const scenarios::Scenario& sc = c_.scenarios[scenario];
  model::Reconstruction views;
  try {
    views = model::prepare_views(p, sc, o_.config.stages, &*ctx->poses, &ctx->cloud_cache);
  } catch (const std::exception& e) {
    fail_all(e.what(), methods);
    return;
  }
  // The frontal view's part of the reference distances, measured once for the group's methods;
  // its time goes to the first cell's evaluation time.
  std::optional<model::FrontalShare> frontal_share;
  double share_ms = 0.0;
  if (ctx->reference && views.status == "ok" && !views.views[1].wpc.points.empty()) {
    const auto t_share = Clock::now();
    try {
      frontal_share =
          model::share_frontal(*ctx->reference, views.views[1].wpc, views.views[1].depth_frame_id);
    } catch (const std::exception&) {
      frontal_share.reset();  // each cell then measures its whole model, and fails on its own
    }
    share_ms = ms_since(t_share);
  }
  // The pre-alignments and the coarse stage do not depend on the fine method: once per group.
  std::optional<model::RegistrationStart> start;
  if (views.status == "ok") {
    try {
      start = model::start_registration(views, o_.config.stages);
    } catch (const std::exception&) {
      start.reset();  // each cell then starts on its own, and fails on its own
    }
  }
  for (const std::size_t m : methods) {
    if (detail::stop_signal())
      return;  // interrupted: this cell is not started, --resume computes it
    const auto t_cell = Clock::now();
    ResultRow row = ctx->base;
    const ResultRow id = row_for(patient, scenario, m);
    for (const char* k : {"patient", "scenario", "method", "status", "profile", "schema_version",
                          "git_revision", "config_hash"})
      row.set(k, id.text(k));
    row.set("time_poses_ms", ctx->time_poses_ms);
    row.set("time_segmentation_ms", views.time_segmentation_ms);
    row.set("time_clouds_ms", views.time_clouds_ms);
    try {
      if (views.status != "ok") throw std::runtime_error(views.message);
      const auto method = reg::make_method(c_.methods[m], method_configs_[m]);
      model::Reconstruction r =
          model::register_and_merge(p, views, *method, o_.config.stages, start ? &*start : nullptr);
      row.set("frame_left", std::to_string(r.views[0].depth_frame_id));
      row.set("frame_frontal", std::to_string(r.views[1].depth_frame_id));
      row.set("frame_right", std::to_string(r.views[2].depth_frame_id));
      detail::set_registration(row, "left", r.left);
      detail::set_registration(row, "right", r.right);
      row.set("model_points", std::to_string(r.model.size()));
      row.set("time_registration_ms", r.time_registration_ms);
      row.set("time_model_ms", r.time_model_ms);
      const std::string measures_note = detail::set_measures(
          row, p, r, ctx->reference ? &*ctx->reference : nullptr,
          frontal_share ? &*frontal_share : nullptr, sc, c_.mesh, std::exchange(share_ms, 0.0));
      if (o_.save_models && r.model.size() > 0) {
        const fs::path dir = o_.out / "models" / patient;
        io::Mesh mesh;
        mesh.vertices = r.model.points;
        if (r.model.rgb.size() == r.model.points.size()) mesh.colors = r.model.rgb;
        try {
          std::error_code ec;
          fs::create_directories(dir, ec);
          if (ec) throw io::DatasetError(dir, "cannot be created: " + ec.message());
          io::write_ply(dir / (sc.name + "_" + c_.methods[m] + ".ply"), mesh);
        } catch (const io::DatasetError& e) {
          // The disk, not the patient: the cell is not finished, and --resume computes it.
          stop_on_write_error(std::string(e.what()) + "; the sweep stopped, the rows before it " +
                              "are kept (run it again with --resume)");
          return;
        }
      }
      if (r.status != "ok") {
        row.set("status", r.status);
        row.set("message", one_line(r.message));
      }
      std::string notes = ctx->pose_note;
      if (!views.notes.empty()) notes += (notes.empty() ? "" : "; ") + views.notes;
      if (!measures_note.empty()) notes += (notes.empty() ? "" : "; ") + measures_note;
      if (!notes.empty()) row.set("notes", one_line(notes));
    } catch (const std::exception& e) {
      row.set("status", std::string("failed"));
      row.set("message", one_line(e.what()));
    }
    row.set("time_cell_ms", ms_since(t_cell));
    finish(std::move(row), ms_since(t_cell) / 1000.0);
  }
}

void Runner::interleave_patients() {
  // A patient's shared work (poses, segmentation scores, the reference) is prepared by the first
  // worker that needs it, while any other worker needing it waits. In patient order every worker
  // starts on the same patient; round-robin over `jobs` patients at a time they each prepare
  // their own at once. The results file is rewritten in sweep order at the end.
  const auto jobs = static_cast<std::size_t>(std::max(1, o_.jobs));
  if (jobs < 2) return;
  std::vector<std::deque<Group>> by_patient;
  for (auto& g : queue_) {
    if (by_patient.empty() || by_patient.back().front().patient != g.patient)
      by_patient.emplace_back();
    by_patient.back().push_back(std::move(g));
  }
  queue_.clear();
  for (std::size_t first = 0; first < by_patient.size(); first += jobs) {
    const std::size_t last = std::min(by_patient.size(), first + jobs);
    for (bool any = true; any;) {
      any = false;
      for (std::size_t k = first; k < last; ++k) {
        if (by_patient[k].empty()) continue;
        queue_.push_back(std::move(by_patient[k].front()));
        by_patient[k].pop_front();
        any = true;
      }
    }
  }
}

void Runner::worker() {
  if (o_.jobs > 1) {
    // Workers share the cores: each one's OpenMP regions get its share of them.
    omp_set_num_threads(std::max(1, omp_get_num_procs() / o_.jobs));
  }
  for (;;) {
    Group g;
    {
      std::lock_guard<std::mutex> lock(queue_mutex_);
      if (queue_.empty() || stopping_ || detail::stop_signal()) return;
      g = std::move(queue_.front());
      queue_.pop_front();
    }
    try {
      run_group(g.patient, g.scenario, g.methods);
    } catch (const std::exception& e) {  // a bug, not a data problem: still only this group
      log(fmt::format("{} {}: unexpected error: {}", g.patient, c_.scenarios[g.scenario].name,
                      e.what()));
    }
    release(g.patient);
  }
}

SweepOutcome Runner::run() {
  start_ = Clock::now();
  hash_ = c_.config_hash();
  revision_ = git_revision();
  plan();
  open_results();
  log_.open(o_.out / "sweep.log", std::ios::app);
  outcome_.cells = static_cast<int>(planned_.size());
  outcome_.results = results_file_;
  for (const Group& planned : planned_groups_) {
    Group g{planned.patient, planned.scenario, {}};
    for (const std::size_t m : planned.methods) {
      if (!done_keys_.count(g.patient + "/" + c_.scenarios[g.scenario].name + "/" + c_.methods[m]))
        g.methods.push_back(m);
    }
    if (g.methods.empty()) continue;
    auto& ctx = contexts_[g.patient];
    if (!ctx) ctx = std::make_shared<PatientContext>();
    ++ctx->groups_left;
    queue_.push_back(std::move(g));
  }
  interleave_patients();
  // The run's manifest, for the report (and `merge`, which checks that shards agree on it).
  std::string shard_lines;
  if (o_.shard) {
    shard_lines = fmt::format("shard: {}\nsweep_cells: {}\n", o_.shard->text(),
                              patients_.size() * c_.scenarios.size() * c_.methods.size());
  }
  io::write_text_file(
      o_.out / "run.yaml",
      fmt::format("format: torsobench-run/1\nsweep: {}\nsweep_file: {}\ndataset: {}\n"
                  "dataset_name: {}\ndataset_hash: {}\nconfig_hash: {}\ngit_revision: {}\n"
                  "jobs: {}\nstarted: {}\ncells: {}\n{}",
                  io::yaml_quoted(c_.name), io::yaml_quoted(c_.file.string()),
                  io::yaml_quoted(fs::absolute(o_.dataset).string()),
                  io::yaml_quoted(io::read_dataset_info(o_.dataset).name),
                  detail::dataset_hash(o_.dataset), hash_, io::yaml_quoted(revision_), o_.jobs,
                  detail::now_text(), outcome_.cells, shard_lines));
  // The cells this run plans, for `merge`: a shard's results.csv is complete when it has them all.
  std::string cells;
  for (const auto& k : planned_) cells += k + "\n";
  io::write_text_file(o_.out / "cells.txt", cells);
  // Every stage parameter the run used, as a file `--stages` reads back.
  io::write_text_file(o_.out / "stages.yaml", model::stages_yaml(c_.stages));
  log(
      fmt::format("sweep {} ({}) on {}{}: {} cells, {} already in results.csv, {} groups on {} "
                  "worker(s); configuration {}, revision {}",
                  c_.name, c_.file.string(), o_.dataset.string(),
                  o_.shard ? ", shard " + o_.shard->text() : std::string(), outcome_.cells,
                  outcome_.resumed, queue_.size(), o_.jobs, hash_, revision_));
  std::vector<std::thread> workers;
  {
    const detail::StopSignals signals;
    for (int j = 0; j < std::max(1, o_.jobs); ++j) workers.emplace_back([this] { worker(); });
    for (auto& w : workers) w.join();
    outcome_.interrupted_by = detail::stop_signal();
  }
  results_.close();
  if (stopping_) throw std::runtime_error(write_error_);
  if (outcome_.interrupted_by != 0) {
    // The rows on disk are whole lines in finishing order; the sweep-order rewrite waits for
    // the run that completes them.
    outcome_.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
    log(
        fmt::format("sweep {} interrupted by {}: {} of {} cells in results.csv ({} computed now); "
                    "run it again with --resume to finish",
                    c_.name, outcome_.interrupted_by == SIGINT ? "SIGINT" : "SIGTERM",
                    outcome_.computed + outcome_.resumed, outcome_.cells, outcome_.computed));
    return outcome_;
  }
  // Sweep order, so that the file does not depend on which worker finished first.
  std::vector<ResultRow> rows = reports::read_results(results_file_, true);
  std::map<std::string, std::size_t> order;
  for (const auto& k : planned_) order.emplace(k, order.size());
  std::stable_sort(rows.begin(), rows.end(), [&](const ResultRow& a, const ResultRow& b) {
    return order[a.key()] < order[b.key()];
  });
  reports::apply_method_consensus(rows);  // a shard holds whole groups: merge keeps it
  reports::write_results(results_file_, rows);
  outcome_.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
  log(fmt::format("sweep {} finished: {} cells ({} computed, {} resumed), {} failed, {:.1f} s",
                  c_.name, outcome_.cells, outcome_.computed, outcome_.resumed, outcome_.failed,
                  outcome_.seconds));
  return outcome_;
}

}  // namespace

SweepOutcome run_sweep(const SweepOptions& options) { return Runner(options).run(); }

}  // namespace tb::sweep
