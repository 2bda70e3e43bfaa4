#include "scenarios/runner.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <omp.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <deque>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <thread>
#include <utility>

#include "eval/pose_hits.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/hash.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/clinical.hpp"
#include "pipeline/model/color_correction.hpp"
#include "pipeline/model/reference_eval.hpp"
#include "pipeline/model/segmentation_eval.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/registration/method.hpp"
#include "pipeline/surface/surface.hpp"
#include "reports/results.hpp"

namespace tb::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using reports::ResultRow;

double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

std::string one_line(std::string s) {
  std::replace(s.begin(), s.end(), '\n', ' ');
  std::replace(s.begin(), s.end(), '\r', ' ');
  return s;
}

// What a patient's cells share: computed once by the first worker that needs it.
struct PatientContext {
  std::mutex mutex;
  bool ready = false;
  std::string error;  // non-empty: the patient cannot be run; every cell fails with it
  std::optional<io::Patient> patient;
  std::optional<pose::PatientPoses> poses;
  std::optional<model::ReferenceScan> reference;
  model::ViewCache cloud_cache;  // clouds the patient's scenarios share (S2-S4: the same wPC)
  ResultRow base;                // the patient-level columns (site, pose hits, segmentation scores)
  double time_poses_ms = 0.0;
  std::string pose_note;  // for the notes column
  int groups_left = 0;    // (patient, scenario) groups still to run; at 0 the context is freed
};

// The clinical measures (schema 6, docs/clinical.md) of a surface against the truth: each
// breast's volume and its error (in % but for a mastectomy's, whose truth is a hollow of a few
// mL), the nipples' errors, the asymmetry's, the inter-nipple and notch-to-nipple distances',
// the folds' height difference's. `prefix` "reference_": the reference scan's own volume and
// nipple errors, what the measure costs before any reconstruction.
void set_clinical(ResultRow& row, const model::ClinicalMeasures& m, const model::BreastsTruth& t,
                  const std::string& prefix) {
  const model::ClinicalMeasures truth = model::truth_measures(t);
  for (std::size_t s = 0; s < 2; ++s) {
    const std::string side = s == 0 ? "left" : "right";
    const double error_ml = (m.volume_mm3[s] - truth.volume_mm3[s]) / 1e3;
    if (prefix.empty()) {
      row.set("breast_volume_" + side + "_ml", m.volume_mm3[s] / 1e3);
      row.set("breast_volume_error_" + side + "_ml", error_ml);
      row.set("treatment_" + side, t.sides[s].treatment);
    }
    if (t.sides[s].treatment != "mastectomy" && truth.volume_mm3[s] > 0.0)
      row.set(prefix + "breast_volume_error_" + side + "_pct",
              100.0 * error_ml * 1e3 / truth.volume_mm3[s]);
    if (t.sides[s].treatment != "mastectomy")
      row.set(prefix + "nipple_error_" + side + "_mm", (m.nipple[s] - truth.nipple[s]).norm());
    if (prefix.empty() && t.sides[s].treatment != "mastectomy")
      row.set("notch_nipple_error_" + side + "_mm",
              m.notch_to_nipple_mm[s] - truth.notch_to_nipple_mm[s]);
  }
  if (!prefix.empty()) return;
  if (t.sides[0].treatment != "mastectomy" && t.sides[1].treatment != "mastectomy") {
    row.set("volume_asymmetry_error_pp", m.asymmetry_pct - truth.asymmetry_pct);
    row.set("inter_nipple_error_mm", m.inter_nipple_mm - truth.inter_nipple_mm);
  }
  row.set("fold_difference_error_mm", m.fold_difference_mm - truth.fold_difference_mm);
}

void fill_patient(PatientContext& c, const fs::path& dataset, const std::string& id,
                  const model::ReconstructOptions& o, bool clinical) {
  c.patient.emplace(io::Patient::open(dataset, id));
  const io::Patient& p = *c.patient;
  c.base.set("site", p.info().site);
  const auto frames = static_cast<std::int64_t>(p.depth_frames().size());
  c.base.set("footage_frames", std::to_string(frames));
  const auto t = Clock::now();
  c.poses = pose::select_patient_poses(p, o.pose, o.pairing);
  c.time_poses_ms = ms_since(t);
  const double sigma = c.poses->selection.sigma_frames;
  if (sigma > 0.0) {
    c.base.set("pose_sigma_frames", sigma);
    if (sigma != o.pose.smoothing_sigma_frames) {
      c.pose_note =
          fmt::format("pose selection: sigma adapted from {:g} to {:g} frames ({} paired)",
                      o.pose.smoothing_sigma_frames, sigma, c.poses->pairing.pairs.size());
    }
  }
  const char* names[3] = {"left", "frontal", "right"};
  const std::optional<io::PoseAnnotations> annotations =
      p.has_pose_annotations() ? std::optional<io::PoseAnnotations>(p.read_pose_annotations())
                               : std::nullopt;
  if (annotations) {
    const io::PoseAnnotations& a = *annotations;
    for (const io::View v : io::kViews) {
      const auto k = static_cast<std::size_t>(v);
      const std::string n = names[k];
      if (!c.poses->selection.ok()) {
        c.base.set_flag("pose_hit_" + n, false);  // a failed selection misses every pose
        continue;
      }
      const auto& iv = a.interval(v);
      const eval::PoseHit h = eval::evaluate_pose(c.poses->frame_ids[k], iv.first, iv.last, frames);
      c.base.set_flag("pose_hit_" + n, h.hit);
      c.base.set("pose_distance_" + n + "_frames", static_cast<double>(h.distance_frames));
      c.base.set("pose_distance_" + n + "_pct", h.distance_pct);
    }
  }
  if (annotations && annotations->manual) {
    const model::SegmentationEvaluation e = model::evaluate_segmentation(p, o.segmentation);
    for (std::size_t k = 0; k < model::kEvaluatedSegments.size(); ++k) {
      if (!e.scores[k]) continue;
      const std::string s = model::kEvaluatedSegments[k];
      c.base.set("jaccard_" + s, e.scores[k]->jaccard);
      c.base.set("dice_" + s, e.scores[k]->dice);
      c.base.set("missing_area_" + s + "_pct", e.scores[k]->missing_pct);
    }
  }
  c.reference = model::load_reference(p);
  if (clinical && c.reference && c.reference->breasts) {
    try {
      set_clinical(c.base,
                   model::measure_breasts(c.reference->mesh.vertices, c.reference->mesh.faces,
                                          *c.reference->breasts),
                   *c.reference->breasts, "reference_");
    } catch (const std::invalid_argument& e) {
      c.pose_note += (c.pose_note.empty() ? "" : "; ") +
                     std::string("no clinical measures on the reference: ") + e.what();
    }
  }
}

void set_registration(ResultRow& row, const std::string& side, const model::LateralResult& lr) {
  const reg::ViewRegistration& v = lr.registration;
  row.set("rotation_error_" + side + "_deg", lr.rotation_error_deg);
  row.set("translation_error_" + side + "_mm", lr.translation_error_mm);
  row.set("pre_rotation_error_" + side + "_deg", lr.pre_rotation_error_deg);
  row.set("pre_translation_error_" + side + "_mm", lr.pre_translation_error_mm);
  row.set("coarse_rotation_error_" + side + "_deg", lr.coarse_rotation_error_deg);
  row.set("coarse_translation_error_" + side + "_mm", lr.coarse_translation_error_mm);
  row.set_flag("converged_" + side, v.fine.converged);
  row.set("reason_" + side, v.fine.reason);
  row.set("iterations_" + side, std::to_string(v.fine.iterations));
  row.set("fitness_" + side + "_mm2", v.fine.fitness);
  row.set("inlier_rms_" + side + "_mm", v.fine.inlier_rms_mm);
  row.set_flag("identity_flag_" + side, v.fine.identity_flag);
  row.set_flag("iteration_cap_hit_" + side, v.fine.iteration_cap_hit);
  row.set_flag("coarse_accepted_" + side, v.coarse_accepted);
  row.set("coarse_turn_" + side + "_deg", v.coarse_turn_deg);
  row.set("keypoints_" + side, std::to_string(v.keypoints_source));
  row.set("time_registration_" + side + "_ms", v.time_ms);
  row.set("time_fine_" + side + "_ms", v.fine.time_ms);
}

// The model's surface (schema 5): made, measured against the reference when there is one; a
// model that cannot be meshed leaves the columns empty and says why in the notes.
std::string set_mesh(ResultRow& row, const model::Reconstruction& r,
                     const model::ReferenceScan* reference, const model::FrontalShare* share) {
  surface::SurfaceStats st;
  io::Mesh mesh;
  try {
    mesh = surface::reconstruct_surface(r.model.points, surface::SurfaceOptions{}, &st);
  } catch (const std::invalid_argument& e) {
    return std::string("no mesh: ") + e.what();
  }
  row.set("mesh_triangles", std::to_string(st.triangles));
  row.set("mesh_area_mm2", st.area_mm2);
  row.set("mesh_holes", std::to_string(st.holes));
  row.set("mesh_hole_area_mm2", st.hole_area_mm2);
  row.set("time_mesh_ms", st.time_ms);
  if (!reference || mesh.faces.empty()) return "";
  const eval::Comparison c =
      model::compare_mesh_with_reference(*reference, mesh, r.views[1].depth_frame_id, share);
  row.set("mean_mesh_to_ref_mm", c.model_to_reference.stats.mean);
  if (c.model_to_reference_inside)
    row.set("mean_mesh_to_ref_footprint_mm", c.model_to_reference_inside->mean);
  row.set("mean_ref_to_mesh_mm", c.reference_to_model.stats.mean);
  row.set("hausdorff_mesh_mm", c.hausdorff_mm);
  if (!reference->breasts) return "";
  const auto t0 = Clock::now();
  try {
    const std::int64_t frame = r.views[1].depth_frame_id;
    const std::vector<Eigen::Vector3f> placed =
        model::place_in_reference(*reference, mesh.vertices, frame, share);
    // The nipples among the model's points: the mesh's voxels and smoothing flatten them.
    const std::vector<Eigen::Vector3f> points =
        model::place_in_reference(*reference, r.model.points, frame, share);
    set_clinical(row, model::measure_breasts(placed, mesh.faces, *reference->breasts, &points),
                 *reference->breasts, "");
  } catch (const std::invalid_argument& e) {
    return std::string("no clinical measures: ") + e.what();
  }
  row.set("time_clinical_ms", ms_since(t0));
  return "";
}

// The breasts' nipples (in the reference's frame) in the model's.
model::Nipples nipples_in_model_frame(const model::ReferenceScan& reference,
                                      const model::Reconstruction& r,
                                      const model::FrontalShare* share) {
  const Eigen::Matrix4d T_model_reference =
      model::reference_placement(reference, r.views[1].depth_frame_id, share).inverse();
  model::Nipples out;
  for (std::size_t s = 0; s < 2; ++s)
    out[s] = (T_model_reference * reference.breasts->sides[s].nipple.homogeneous()).head<3>();
  return out;
}

// The model's colours (scenario `color_transfer: true`; docs/color.md): scored against the
// reference's vertex colours as the Kinect gave them, corrected with the HD photos (r.model's
// colours change: the mesh and the saved model take the corrected ones), scored again; with
// `color_interpolation: true` the lateral views first take the frontal one's colours. A patient
// without HD photos or coloured reference leaves the columns empty and says why in the notes.
std::string set_color(ResultRow& row, const io::Patient& patient, model::Reconstruction& r,
                      const model::ReferenceScan& reference, const model::FrontalShare* share,
                      bool interpolate) {
  const auto t0 = Clock::now();
  try {
    if (r.model.rgb.size() != r.model.points.size())
      throw std::invalid_argument("the model has no colours");
    const model::ColorScorer scorer(reference, r, share);
    const model::ColorScore raw = scorer.score(r.model.rgb);
    std::optional<model::Nipples> nipples;
    if (interpolate) {
      if (!reference.breasts)
        throw std::invalid_argument(
            "color_interpolation needs ground_truth/breasts.yaml's nipples");
      nipples = nipples_in_model_frame(reference, r, share);
    }
    const model::ColorCorrection done =
        model::correct_model_colors(patient, r, nipples ? &*nipples : nullptr);
    const model::ColorScore after = scorer.score(r.model.rgb);
    row.set("color_de00_raw_mean", raw.mean_de00);
    row.set("color_de00_raw_p95", raw.p95_de00);
    row.set("color_seam_raw_de00", raw.seam_de00);
    row.set("color_uncolored_pct", raw.uncolored_pct);
    row.set("color_de00_mean", after.mean_de00);
    row.set("color_de00_p95", after.p95_de00);
    row.set("color_seam_de00", after.seam_de00);
    row.set("color_points", std::to_string(after.points));
    if (interpolate) {
      row.set("color_from_frontal_points", std::to_string(done.from_frontal));
      row.set("color_interpolated_points", std::to_string(done.interpolated));
    }
  } catch (const std::exception& e) {
    return std::string("no colour transfer: ") + e.what();
  }
  row.set("time_color_ms", ms_since(t0));
  return "";
}

void set_comparison(ResultRow& row, const eval::Comparison& c) {
  for (const auto& [dir, side] :
       {std::pair<std::string, const eval::OneSided*>{"ref_to_model", &c.reference_to_model},
        {"model_to_ref", &c.model_to_reference}}) {
    row.set("mean_" + dir + "_mm", side->stats.mean);
    row.set("median_" + dir + "_mm", side->stats.median);
    row.set("rms_" + dir + "_mm", side->stats.rms);
    row.set("p95_" + dir + "_mm", side->stats.p95);
    row.set("hausdorff_" + dir + "_mm", side->stats.max);
  }
  row.set("hausdorff_mm", c.hausdorff_mm);
  if (const auto& in = c.model_to_reference_inside; in && in->count > 0) {
    row.set("mean_model_to_ref_footprint_mm", in->mean);
    row.set("median_model_to_ref_footprint_mm", in->median);
    row.set("p95_model_to_ref_footprint_mm", in->p95);
    row.set("hausdorff_model_to_ref_footprint_mm", in->max);
  }
  row.set("footprint_model_points_pct", c.inside_share_pct);
  for (const auto& s : c.scores) {
    const std::string tau = fmt::format("{:g}mm", s.tau_mm);
    row.set("precision_" + tau + "_pct", s.precision_pct);
    row.set("recall_" + tau + "_pct", s.recall_pct);
    row.set("fscore_" + tau + "_pct", s.fscore_pct);
  }
}

// dataset.yaml's fingerprint: shards merged into one run must have read the same dataset, which
// may sit at another path on each machine.
std::string dataset_hash(const fs::path& dataset) {
  std::ifstream in(dataset / "dataset.yaml", std::ios::binary);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return fmt::format("{:016x}", io::fnv1a64(text.data(), text.size()));
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

// SIGINT / SIGTERM during a sweep: the first one lets the running cells finish (their rows are
// written) and starts no other; a second one abandons them at once (_exit). Either way every row
// in results.csv is a whole line, and --resume continues the run.
std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal.exchange(sig) != 0) _exit(128 + sig);
  static const char kMsg[] =
      "\ninterrupted: finishing the running cells (interrupt again to abandon them)\n";
  const ssize_t ignored = ::write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
  (void)ignored;
}

class StopSignals {
 public:
  StopSignals() {
    g_stop_signal = 0;
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGINT, &sa, &old_int_);
    ::sigaction(SIGTERM, &sa, &old_term_);
  }
  ~StopSignals() {
    ::sigaction(SIGINT, &old_int_, nullptr);
    ::sigaction(SIGTERM, &old_term_, nullptr);
  }
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ = {};
  struct sigaction old_term_ = {};
};

// One writer per run folder: an exclusive flock on OUT/.lock, held for the sweep's life (the
// kernel drops it when the process ends, however it ends). A second sweep on the folder is
// refused, naming the holder's pid, before it touches results.csv.
class RunLock {
 public:
  explicit RunLock(const fs::path& dir) : file_(dir / ".lock") {
    fd_ = ::open(file_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) {
      throw std::runtime_error(file_.string() +
                               ": cannot open the run's lock file: " + std::strerror(errno));
    }
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      char buf[32] = {};
      const ssize_t n = ::pread(fd_, buf, sizeof(buf) - 1, 0);
      ::close(fd_);
      fd_ = -1;
      std::string holder = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : "";
      while (!holder.empty() && (holder.back() == '\n' || holder.back() == ' ')) holder.pop_back();
      throw std::runtime_error(dir.string() + ": another sweep (pid " +
                               (holder.empty() ? std::string("unknown") : holder) +
                               ") is writing this run folder; wait for it to end, or choose "
                               "another --out");
    }
    // The pid, for the message of a refused sweep; the lock holds even if this write fails.
    const std::string pid = std::to_string(::getpid()) + "\n";
    [[maybe_unused]] const bool written =
        ::ftruncate(fd_, 0) == 0 && ::pwrite(fd_, pid.data(), pid.size(), 0) > 0;
  }
  ~RunLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  fs::path file_;
  int fd_ = -1;
};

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
  const std::string l = now_text() + " " + line;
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
  std::uintmax_t free = 0;
  if (o_.free_space) {
    free = o_.free_space(o_.out);
  } else {
    std::error_code ec;
    const fs::space_info space = fs::space(o_.out, ec);
    if (ec) return;  // a file system that cannot say: the writes' own checks remain
    free = space.available;
  }
  if (free < need) {
    const auto mb = [](std::uintmax_t b) { return fmt::format("{:.1f} MB", b / 1e6); };
    throw std::runtime_error(
        o_.out.string() + ": only " + mb(free) + " free on its disk, and one patient's " +
        (o_.save_models ? "models need" : "rows need") + " about " + mb(need) +
        (o_.save_models ? " (free some space, choose another --out, or pass --no-models)"
                        : " (free some space or choose another --out)"));
  }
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
      fill_patient(*c, o_.dataset, patient, o_.config.stages, c_.mesh);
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
    if (g_stop_signal) return;  // interrupted: this cell is not started, --resume computes it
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
      set_registration(row, "left", r.left);
      set_registration(row, "right", r.right);
      row.set("model_points", std::to_string(r.model.size()));
      row.set("time_registration_ms", r.time_registration_ms);
      row.set("time_model_ms", r.time_model_ms);
      const auto t_eval = Clock::now();
      if (ctx->reference && r.model.size() > 0) {
        set_comparison(
            row, model::compare_with_reference(*ctx->reference, r.model, r.views[1].depth_frame_id,
                                               frontal_share ? &*frontal_share : nullptr));
        if (frontal_share) {
          row.set("reference_alignment", frontal_share->alignment);
          if (frontal_share->alignment != model::kAlignmentGiven)
            row.set("reference_alignment_median_mm", frontal_share->alignment_median_mm);
        }
      }
      row.set("time_evaluation_ms", ms_since(t_eval) + std::exchange(share_ms, 0.0));
      std::string color_note;
      if (sc.color_transfer && r.model.size() > 0 && ctx->reference)
        color_note = set_color(row, *ctx->patient, r, *ctx->reference,
                               frontal_share ? &*frontal_share : nullptr, sc.color_interpolation);
      std::string mesh_note;
      if (c_.mesh && r.model.size() > 0)
        mesh_note = set_mesh(row, r, ctx->reference ? &*ctx->reference : nullptr,
                             frontal_share ? &*frontal_share : nullptr);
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
      if (!mesh_note.empty()) notes += (notes.empty() ? "" : "; ") + mesh_note;
      if (!color_note.empty()) notes += (notes.empty() ? "" : "; ") + color_note;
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
      if (queue_.empty() || stopping_ || g_stop_signal) return;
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
                  io::yaml_quoted(io::read_dataset_info(o_.dataset).name), dataset_hash(o_.dataset),
                  hash_, io::yaml_quoted(revision_), o_.jobs, now_text(), outcome_.cells,
                  shard_lines));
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
    const StopSignals signals;
    for (int j = 0; j < std::max(1, o_.jobs); ++j) workers.emplace_back([this] { worker(); });
    for (auto& w : workers) w.join();
    outcome_.interrupted_by = g_stop_signal;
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
  reports::write_results(results_file_, rows);
  outcome_.seconds = std::chrono::duration<double>(Clock::now() - start_).count();
  log(fmt::format("sweep {} finished: {} cells ({} computed, {} resumed), {} failed, {:.1f} s",
                  c_.name, outcome_.cells, outcome_.computed, outcome_.resumed, outcome_.failed,
                  outcome_.seconds));
  return outcome_;
}

}  // namespace

std::uintmax_t estimated_patient_bytes(int cells_per_patient, bool models, int frame_pixels) {
  const double per_cell = models ? 3.0 * frame_pixels * 0.3 * 15.0 : 8192.0;
  return static_cast<std::uintmax_t>(std::max(1, cells_per_patient) * per_cell);
}

std::string git_revision() {
  if (const char* env = std::getenv("TORSOBENCH_GIT_REVISION")) return env;
  const std::string cmd = std::string("git -C '") + TORSOBENCH_SOURCE_DIR +
                          "' describe --always --dirty --exclude='*' 2>/dev/null";
  std::string out;
  if (FILE* f = popen(cmd.c_str(), "r")) {
    char buf[128];
    while (std::fgets(buf, sizeof buf, f)) out += buf;
    pclose(f);
  }
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  return out.empty() ? "unknown" : out;
}

SweepOutcome run_sweep(const SweepOptions& options) { return Runner(options).run(); }

}  // namespace tb::sweep
