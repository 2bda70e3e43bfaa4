// The sweep definition's validation, and the runner end to end on two short synthetic patients,
// one of them with a corrupt frame: failed rows for that patient only, and a resumed run that
// equals an uninterrupted one.
#include <fcntl.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <fstream>
#include <utility>

#include "ground_truth/synth.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/stage_options.hpp"
#include "reports/csv.hpp"
#include "reports/report.hpp"
#include "reports/results.hpp"
#include "scenarios/merge.hpp"
#include "scenarios/runner.hpp"
#include "scenarios/sweep.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& f, const std::string& s) {
  std::ofstream o(f, std::ios::binary);
  o << s;
}

using tb::testing::error_of;

const char* kSweep =
    "name: t\npatients: all\nscenarios: [S1]\nmethods: [M3, M4]\nprofile: default\n"
    "cell_time_cap_s: 60\n";

// A dataset of one synthetic patient named after it, of `frames` depth frames.
void one_patient_dataset(const fs::path& d, const std::string& id, int frames, std::uint64_t seed) {
  io::DatasetInfo info;
  info.name = id;
  info.patients = {id};
  io::write_dataset_info(d, info);
  gt::synthesize_patient(d, gt::PatientSpec{id, "test", frames, seed, 0}, gt::SynthOptions{});
}

struct SweepFile : ::testing::Test {
  tb::testing::TempDir dir;
  fs::path file = dir / "t.yaml";
  // The sweep file on `dataset` into `out`, without models.
  sweep::SweepOptions options_on(const fs::path& dataset, const fs::path& out) const {
    sweep::SweepOptions o;
    o.dataset = dataset;
    o.out = out;
    o.config = scenarios::load_sweep(file);
    o.save_models = false;
    return o;
  }
  void SetUp() override {
    for (const char* s : {"S1", "S2"}) {
      fs::copy_file(scenarios::default_scenario_dir() / (std::string(s) + ".yaml"),
                    dir / (std::string(s) + ".yaml"));
    }
  }
};

TEST_F(SweepFile, ReadsTheRepositorysSweeps) {
  const auto thesis = scenarios::load_sweep(scenarios::sweep_file("thesis"));
  EXPECT_EQ(thesis.scenarios.size(), 4u);
  EXPECT_EQ(thesis.methods, (std::vector<std::string>{"M1", "M2", "M3", "M4", "M5"}));
  EXPECT_TRUE(thesis.patients.empty());  // all
  const auto ci = scenarios::load_sweep(scenarios::sweep_file("ci"));
  EXPECT_EQ(ci.name, "ci");
  // The hash covers what decides the results, not the name: the two differ only in their
  // datasets today.
  EXPECT_EQ(thesis.config_hash(), ci.config_hash());
}

TEST_F(SweepFile, OverridesAndTheirHash) {
  write_text(file, std::string(kSweep) +
                       "params: {max_iterations: 50}\nmethod_params: {M3: "
                       "{max_iterations: 2}}\n");
  const auto c = scenarios::load_sweep(file);
  EXPECT_EQ(c.overrides_for("M3").at("max_iterations"), 2.0);
  EXPECT_EQ(c.overrides_for("M4").at("max_iterations"), 50.0);
  write_text(file, kSweep);
  EXPECT_NE(scenarios::load_sweep(file).config_hash(), c.config_hash());
}

TEST_F(SweepFile, StagesAreReadAndCoveredByTheHash) {
  write_text(file, kSweep);
  const auto plain = scenarios::load_sweep(file);
  write_text(file, std::string(kSweep) + "stages: {segmentation: {search_below_top_mm: 300}}\n");
  const auto staged = scenarios::load_sweep(file);
  EXPECT_EQ(staged.stages.segmentation.bottom.search_below_top_mm, 300.0);
  EXPECT_NE(staged.config_hash(), plain.config_hash());
  write_text(file, std::string(kSweep) + "stages: {segmentation: {search_below: 300}}\n");
  const std::string e = error_of([&] { scenarios::load_sweep(file); });
  EXPECT_NE(e.find(file.string()), std::string::npos) << e;
  EXPECT_NE(e.find("stages.segmentation.search_below: unknown key"), std::string::npos) << e;
}

TEST_F(SweepFile, BadValuesAreErrorsNamingTheFileAndKey) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {std::string(kSweep) + "jobs: 3\n", "unknown key 'jobs'"},
      {std::string(kSweep) + "params:\n  ? [max_iterations]\n  : 3\n",
       "a key must be a plain value, not a list or a mapping"},
      {std::string(kSweep) + "profile: thesis\n",
       "duplicate key 'profile' at line 7 (first at "
       "line 5)"},
      {"name: t\npatients: all\nscenarios: [S9]\nmethods: [M3]\n", "scenarios: 'S9'"},
      {"name: t\npatients: all\nscenarios: [S1, S1]\nmethods: [M3]\n", "scenarios: 'S1' twice"},
      {"name: t\npatients: all\nscenarios: [S1]\nmethods: [M3]\nprofile: fast\n",
       "profile: 'fast'"},
      {std::string(kSweep) + "method_params: {M5: {max_iterations: 2}}\n",
       "method_params.M5: not one of the sweep's methods"},
      {"name: t\npatients: all\nscenarios: [S1]\nmethods: []\n", "methods: must be a non-empty"},
  };
  for (const auto& [text, expected] : cases) {
    write_text(file, text);
    const std::string e = error_of([&] { scenarios::load_sweep(file); });
    EXPECT_NE(e.find(file.string()), std::string::npos) << text << " -> " << e;
    EXPECT_NE(e.find(expected), std::string::npos) << text << " -> " << e;
  }
}

// Two short synthetic patients; the second one's first depth frame is cut short.
struct TwoPatients {
  tb::testing::TempDir dir{"torsobench_sweep"};
  fs::path corrupt_file;
  TwoPatients() {
    io::DatasetInfo info;
    info.name = "sweep test";
    info.patients = {"SW_1", "SW_2"};
    io::write_dataset_info(dir.path(), info);
    gt::SynthOptions o;
    for (int i = 0; i < 2; ++i) {
      gt::synthesize_patient(
          dir.path(),
          gt::PatientSpec{info.patients[static_cast<std::size_t>(i)], "test", 100, 7, i}, o);
    }
    for (const auto& e : fs::directory_iterator(dir.path() / "SW_2" / "depth")) {
      if (corrupt_file.empty() || e.path() < corrupt_file) corrupt_file = e.path();
    }
    fs::resize_file(corrupt_file, 100);
  }
};

const TwoPatients& data() {
  static const TwoPatients d;
  return d;
}

sweep::SweepOptions options(const fs::path& sweep_file, const fs::path& out, int jobs) {
  sweep::SweepOptions o;
  o.dataset = data().dir.path();
  o.out = out;
  o.config = scenarios::load_sweep(sweep_file);
  o.jobs = jobs;
  o.save_models = false;
  return o;
}

// Every column except the timings.
std::vector<std::vector<std::string>> comparable(const fs::path& results) {
  std::vector<std::vector<std::string>> out;
  for (const auto& r : reports::read_results(results)) {
    std::vector<std::string> cells;
    for (const auto& c : reports::results_columns()) {
      if (!reports::is_timing_column(c)) cells.push_back(r.text(c));
    }
    out.push_back(cells);
  }
  return out;
}

TEST_F(SweepFile, ACorruptPatientFailsAloneAndAResumedRunEqualsAnUninterruptedOne) {
  write_text(file, kSweep);
  // Uninterrupted, two workers.
  const sweep::SweepOutcome full = sweep::run_sweep(options(file, dir / "full", 2));
  EXPECT_EQ(full.cells, 4);
  EXPECT_EQ(full.failed, 2);
  const auto rows = reports::read_results(dir / "full" / "results.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& r : rows) {
    if (r.text("patient") == "SW_1") {
      EXPECT_EQ(r.text("status"), "ok") << r.text("message");
      EXPECT_TRUE(r.number("mean_ref_to_model_mm")) << r.key();
      EXPECT_TRUE(r.number("rotation_error_left_deg")) << r.key();
      EXPECT_TRUE(r.number("jaccard_wPC_F")) << r.key();
      // Schema 3: the footprint keeps part of the model, and its mean is below the whole's.
      const auto share = r.number("footprint_model_points_pct");
      ASSERT_TRUE(share) << r.key();
      EXPECT_GT(*share, 0.0);
      EXPECT_LT(*share, 100.0);
      EXPECT_LT(*r.number("mean_model_to_ref_footprint_mm"), *r.number("mean_model_to_ref_mm"));
      EXPECT_TRUE(r.number("fscore_5mm_pct")) << r.key();
    } else {
      EXPECT_EQ(r.text("status"), "failed");
      // The loader's message, naming the broken file.
      EXPECT_NE(r.text("message").find(data().corrupt_file.filename().string()), std::string::npos)
          << r.text("message");
    }
  }
  // The report marks the broken patient: in the failed cells, and as failed in the pose table
  // (where it counts as a miss), with the loader's message.
  const reports::ReportOutcome rep = reports::write_report({dir / "full", {}, {}, "auto"});
  EXPECT_EQ(rep.failed_cells, 2);
  // Every finished cell carries a verdict; the suspect ones are listed before the headline.
  int suspect = 0;
  for (const auto& r : rows) {
    if (r.text("status") != "ok") continue;
    EXPECT_TRUE(r.text("suspect") == "true" || r.text("suspect") == "false") << r.key();
    suspect += r.text("suspect") == "true" ? 1 : 0;
  }
  EXPECT_EQ(rep.suspect_cells, suspect);
  const reports::CsvTable sus = reports::read_csv(dir / "full" / "tables" / "suspect_cells.csv");
  EXPECT_EQ(sus.header,
            (std::vector<std::string>{"patient", "scenario", "method", "suspect_reasons"}));
  EXPECT_EQ(sus.rows.size(), static_cast<std::size_t>(suspect));
  const std::string md = io::read_text_file(dir / "full" / "report.md");
  ASSERT_NE(md.find("Suspect cells"), std::string::npos);
  EXPECT_LT(md.find("Suspect cells"), md.find("Headline"));
  EXPECT_TRUE(fs::exists(dir / "full" / "tables" / "convergence.csv"));
  EXPECT_TRUE(fs::exists(dir / "full" / "tables" / "headline_paired.csv"));
  const reports::CsvTable b1 = reports::read_csv(dir / "full" / "tables" / "table_B_1.csv");
  ASSERT_GE(b1.rows.size(), 2u);
  EXPECT_EQ(b1.rows[1][0], "SW_2");
  EXPECT_EQ(b1.rows[1][7], "failed");
  EXPECT_NE(b1.rows[1][8].find(data().corrupt_file.filename().string()), std::string::npos);
  // A kill after the first cell, in the middle of writing the second: keep the header, one row
  // and half of the next.
  fs::create_directories(dir / "resumed");
  std::ifstream in(dir / "full" / "results.csv");
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  write_text(dir / "resumed" / "results.csv",
             header + "\n" + first + "\n" + second.substr(0, second.size() / 2));
  sweep::SweepOptions again = options(file, dir / "resumed", 1);
  EXPECT_NE(error_of([&] { sweep::run_sweep(again); }).find("pass --resume"), std::string::npos);
  again.resume = true;
  const sweep::SweepOutcome resumed = sweep::run_sweep(again);
  EXPECT_EQ(resumed.resumed, 1);
  EXPECT_EQ(resumed.computed, 3);
  EXPECT_EQ(comparable(dir / "resumed" / "results.csv"), comparable(dir / "full" / "results.csv"));
  // Resuming a finished run computes nothing.
  EXPECT_EQ(sweep::run_sweep(again).computed, 0);
}

TEST_F(SweepFile, ThreeShardsMergedEqualTheWholeSweepAndResumeKeepsItsShard) {
  // Two patients in three shards: one patient each and an empty third shard.
  write_text(file, kSweep);
  const sweep::SweepOutcome full = sweep::run_sweep(options(file, dir / "whole", 2));
  std::vector<fs::path> shards;
  int cells = 0;
  for (int i = 0; i < 3; ++i) {
    sweep::SweepOptions o = options(file, dir / "shards" / std::to_string(i), 1);
    o.shard = scenarios::Shard{i, 3};
    cells += sweep::run_sweep(o).cells;
    shards.push_back(o.out);
  }
  EXPECT_EQ(cells, full.cells);
  EXPECT_EQ(reports::read_results(shards[2] / "results.csv").size(), 0u);
  EXPECT_EQ(reports::read_run_manifest(shards[1]).at("shard"), "1/3");
  const sweep::MergeOutcome m = sweep::merge_runs({shards, dir / "merged", false});
  EXPECT_EQ(m.cells, full.cells);
  EXPECT_EQ(m.failed, full.failed);
  EXPECT_EQ(comparable(dir / "merged" / "results.csv"), comparable(dir / "whole" / "results.csv"));
  // A shard's folder resumes as that shard only: another --shard (or none) would keep or drop
  // the wrong rows.
  sweep::SweepOptions wrong = options(file, shards[0], 1);
  wrong.resume = true;
  wrong.shard = scenarios::Shard{1, 3};
  std::string e = error_of([&] { sweep::run_sweep(wrong); });
  EXPECT_NE(e.find("this run is shard 0/3, not 1/3"), std::string::npos) << e;
  wrong.shard.reset();
  e = error_of([&] { sweep::run_sweep(wrong); });
  EXPECT_NE(e.find("this run is shard 0/3, not none"), std::string::npos) << e;
  wrong.shard = scenarios::Shard{0, 3};
  EXPECT_EQ(sweep::run_sweep(wrong).computed, 0);
}

TEST_F(SweepFile, ASecondSweepOnTheSameFolderIsRefusedNamingTheHolder) {
  // Another sweep holds the folder's lock (flock conflicts between two opens, even in one
  // process): this one is refused before it writes anything.
  write_text(file, kSweep);
  fs::create_directories(dir / "out");
  const int fd = ::open((dir / "out" / ".lock").c_str(), O_RDWR | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  ASSERT_EQ(::write(fd, "4242\n", 5), 5);
  const std::string e = error_of([&] { sweep::run_sweep(options(file, dir / "out", 1)); });
  EXPECT_NE(e.find("another sweep (pid 4242) is writing this run folder"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "out" / "results.csv"));
  ::close(fd);
}

TEST_F(SweepFile, AFailedAppendStopsTheSweepAndResumeCompletesIt) {
  // A file-size limit just above results.csv's header makes the first row's append fail as a
  // full disk would: the sweep stops with the error, naming the file, and counts nothing more
  // as finished; resumed without the limit it ends equal to an uninterrupted run.
  write_text(file, kSweep);
  const sweep::SweepOutcome full = sweep::run_sweep(options(file, dir / "full", 1));
  ASSERT_EQ(full.computed, 4);
  const auto header = static_cast<rlim_t>(reports::results_header_line().size());
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);  // the write fails with EFBIG instead
  rlimit small = old;
  small.rlim_cur = header + 200;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  const std::string e = error_of([&] { sweep::run_sweep(options(file, dir / "cut", 1)); });
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(e.find((dir / "cut" / "results.csv").string() + ": cannot append the row of "),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("File too large"), std::string::npos) << e;
  sweep::SweepOptions again = options(file, dir / "cut", 1);
  again.resume = true;
  const sweep::SweepOutcome resumed = sweep::run_sweep(again);
  EXPECT_EQ(resumed.computed + resumed.resumed, 4);
  EXPECT_EQ(comparable(dir / "cut" / "results.csv"), comparable(dir / "full" / "results.csv"));
}

TEST_F(SweepFile, AModelThatCannotBeWrittenStopsTheSweepAndResumeCompletesIt) {
  // A file-size limit that holds results.csv's rows but not a model: the first model's write
  // fails as on a full disk. That is the disk's failure, not the patient's: the sweep stops with
  // the error naming the model file, its cell is not counted, and a resume completes the run.
  write_text(file, kSweep);
  sweep::SweepOptions with_models = options(file, dir / "full", 1);
  with_models.save_models = true;
  ASSERT_EQ(sweep::run_sweep(with_models).computed, 4);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = 64 * 1024;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  sweep::SweepOptions cut = options(file, dir / "cut", 1);
  cut.save_models = true;
  const std::string e = error_of([&] { sweep::run_sweep(cut); });
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &old), 0);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(e.find((dir / "cut" / "models").string()), std::string::npos) << e;
  EXPECT_NE(e.find(".ply: write failed: File too large"), std::string::npos) << e;
  EXPECT_NE(e.find("--resume"), std::string::npos) << e;
  EXPECT_TRUE(reports::read_results(dir / "cut" / "results.csv").empty());
  cut.resume = true;
  const sweep::SweepOutcome resumed = sweep::run_sweep(cut);
  EXPECT_EQ(resumed.computed, 4);
  EXPECT_EQ(comparable(dir / "cut" / "results.csv"), comparable(dir / "full" / "results.csv"));
}

TEST_F(SweepFile, TooLittleFreeSpaceForOnePatientsModelsRefusesToStart) {
  write_text(file, kSweep);
  sweep::SweepOptions o = options(file, dir / "out", 1);
  o.save_models = true;
  // 2 cells of a patient need 2 x 3 x W x H x 0.3 x 15 bytes (W x H of its depth frames).
  const std::string first = io::read_dataset_info(data().dir.path()).patients.at(0);
  const io::Calibration cal =
      io::read_calibration(io::PatientPaths(data().dir.path() / first).calibration_yaml);
  const int pixels = cal.depth.width * cal.depth.height;
  const std::uintmax_t need = sweep::estimated_patient_bytes(2, true, pixels);
  EXPECT_EQ(need, 2u * 3u * static_cast<std::uintmax_t>(pixels) * 3u * 15u / 10u);
  o.free_space = [&](const fs::path&) { return need - 1; };
  const std::string e = error_of([&] { sweep::run_sweep(o); });
  const std::string mb = fmt::format("{:.1f} MB", need / 1e6);
  EXPECT_NE(e.find((dir / "out").string() + ": only " + mb +
                   " free on its disk, and one patient's models need about " + mb),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("--no-models"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "out" / "results.csv"));
  o.free_space = [&](const fs::path&) { return need; };
  o.save_models = false;  // rows only: 16 KB is plenty
  EXPECT_EQ(sweep::run_sweep(o).computed, 4);
}

TEST_F(SweepFile, AnInterruptFinishesTheRunningCellStartsNoOtherAndResumeCompletesTheRun) {
  // SIGINT after the first row: the sweep ends with the signal in its outcome (the CLI exits
  // 128 + it), results.csv holds that whole row, and --resume gives an uninterrupted run's rows.
  write_text(file, kSweep);
  const sweep::SweepOutcome full = sweep::run_sweep(options(file, dir / "full", 1));
  ASSERT_EQ(full.computed, 4);
  for (const int sig : {SIGINT, SIGTERM}) {
    const fs::path out = dir / ("cut" + std::to_string(sig));
    sweep::SweepOptions o = options(file, out, 1);
    bool raised = false;
    o.on_progress = [&](const sweep::Progress&) {
      if (!std::exchange(raised, true)) std::raise(sig);
    };
    const sweep::SweepOutcome cut = sweep::run_sweep(o);
    EXPECT_EQ(cut.interrupted_by, sig);
    EXPECT_EQ(cut.computed, 1);
    EXPECT_EQ(reports::read_results(out / "results.csv").size(), 1u);
    struct sigaction now {};
    ::sigaction(sig, nullptr, &now);
    EXPECT_EQ(now.sa_handler, SIG_DFL) << "the sweep must restore the signal's disposition";
    sweep::SweepOptions again = options(file, out, 1);
    again.resume = true;
    const sweep::SweepOutcome resumed = sweep::run_sweep(again);
    EXPECT_EQ(resumed.interrupted_by, 0);
    EXPECT_EQ(resumed.resumed, 1);
    EXPECT_EQ(resumed.computed, 3);
    EXPECT_EQ(comparable(out / "results.csv"), comparable(dir / "full" / "results.csv"));
  }
}

TEST_F(SweepFile, FortyFramesRunS2WithAnAdaptedSigmaSaidInTheResults) {
  // A 40-frame recording: sigma 10 needs 61 frames, so the smoothing adapts.
  one_patient_dataset(dir / "short", "SHORT", 40, 11);
  write_text(file, "name: t\npatients: all\nscenarios: [S2]\nmethods: [M4]\n");
  sweep::SweepOptions o;
  o.dataset = dir / "short";
  o.out = dir / "out";
  o.config = scenarios::load_sweep(file);
  o.save_models = false;
  const sweep::SweepOutcome r = sweep::run_sweep(o);
  EXPECT_EQ(r.failed, 0);
  const auto rows = reports::read_results(dir / "out" / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].text("status"), "ok") << rows[0].text("message");
  // Of the 40 frames, those that pair with a colour frame within 70 ms are smoothed: sigma is
  // (paired - 1) / 6, between the floor of 2 and the 10 that needs 61.
  ASSERT_TRUE(rows[0].number("pose_sigma_frames"));
  const double sigma = *rows[0].number("pose_sigma_frames");
  EXPECT_GE(sigma, 2.0);
  EXPECT_LE(sigma, 39.0 / 6.0);
  EXPECT_NE(rows[0].text("notes").find(fmt::format("sigma adapted from 10 to {:g} frames", sigma)),
            std::string::npos)
      << rows[0].text("notes");
  // The run folder says which stage parameters it ran with, as a file --stages reads back.
  EXPECT_EQ(model::stages_text(model::load_stages_file(dir / "out" / "stages.yaml")),
            model::stages_text(o.config.stages));
}

TEST_F(SweepFile, MeshTrueMeshesEveryModelAndMeasuresTheMesh) {
  // `mesh: true` fills schema 5's columns; it enters the hash only when on (the hashes of the
  // repository's sweeps stay as they were); a value other than true/false is the file's error.
  one_patient_dataset(dir / "mesh", "MESH", 60, 5);
  const std::string base = "name: t\npatients: all\nscenarios: [S1]\nmethods: [M4]\n";
  write_text(file, base + "mesh: false\n");
  const std::string off = scenarios::load_sweep(file).config_hash();
  write_text(file, base);
  EXPECT_EQ(scenarios::load_sweep(file).config_hash(), off);
  write_text(file, base + "mesh: 1\n");
  EXPECT_NE(error_of([&] { scenarios::load_sweep(file); }).find("mesh: must be true or false"),
            std::string::npos);
  write_text(file, base + "mesh: true\n");
  const sweep::SweepOptions o = options_on(dir / "mesh", dir / "out");
  EXPECT_NE(o.config.config_hash(), off);
  EXPECT_EQ(sweep::run_sweep(o).failed, 0);
  const auto rows = reports::read_results(dir / "out" / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  const auto& r = rows[0];
  ASSERT_EQ(r.text("status"), "ok") << r.text("message");
  ASSERT_TRUE(r.number("mesh_triangles") && r.number("mean_mesh_to_ref_footprint_mm"));
  EXPECT_GT(*r.number("mesh_triangles"), 10000.0);
  EXPECT_GT(*r.number("mesh_area_mm2"), 1e5);  // a torso's front and sides: over 10 dm²
  EXPECT_TRUE(r.number("time_mesh_ms"));
  // Issue #21's bound: the surface no farther from the reference than the cloud + 0.3 mm (both
  // inside the footprint), and the reference no farther from it.
  EXPECT_LE(*r.number("mean_mesh_to_ref_footprint_mm"),
            *r.number("mean_model_to_ref_footprint_mm") + 0.3);
  EXPECT_LE(*r.number("mean_ref_to_mesh_mm"), *r.number("mean_ref_to_model_mm") + 0.3);
  // Schema 6: the clinical measures of the mesh against breasts.yaml, and the reference's own.
  // The bounds are loose (a 60-frame patient; thesis7's numbers are in docs/clinical.md): a
  // volume within 40 % and a nipple within 15 mm say the measure found the breast at all.
  for (const std::string side : {"left", "right"}) {
    ASSERT_TRUE(r.number("breast_volume_" + side + "_ml")) << side;
    EXPECT_GT(*r.number("breast_volume_" + side + "_ml"), 10.0) << side;
    EXPECT_EQ(r.text("treatment_" + side).empty(), false) << side;
    if (r.text("treatment_" + side) == "mastectomy") continue;
    ASSERT_TRUE(r.number("breast_volume_error_" + side + "_pct")) << side;
    EXPECT_LT(std::abs(*r.number("breast_volume_error_" + side + "_pct")), 40.0) << side;
    ASSERT_TRUE(r.number("nipple_error_" + side + "_mm")) << side;
    EXPECT_LT(*r.number("nipple_error_" + side + "_mm"), 15.0) << side;
    EXPECT_TRUE(r.number("reference_breast_volume_error_" + side + "_pct")) << side;
  }
  EXPECT_TRUE(r.number("time_clinical_ms"));
  // The report gains the surface's and the clinical measures' tables.
  reports::write_report({dir / "out", {}, {}, "auto"});
  EXPECT_TRUE(fs::exists(dir / "out" / "tables" / "surface.csv"));
  EXPECT_TRUE(fs::exists(dir / "out" / "tables" / "clinical.csv"));
}

TEST_F(SweepFile, AColorTransferScenarioCorrectsTheModelsColoursWithTheHdPhotos) {
  // `color_transfer: true` in a scenario (docs/color.md): the model's colours scored against the
  // reference's (the phantom's albedo) before and after eq. 3.1's transfer to the HD photos'
  // statistics. The generator's photos are the albedo under even light, so the transfer must
  // bring the colours closer on average and at the seams; the hash moves only when it is on; a
  // missing photo leaves the columns empty and names the file in the notes.
  one_patient_dataset(dir / "color", "COLOR", 60, 7);
  std::ifstream in(dir / "S1.yaml");
  const std::string s1((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write_text(dir / "S1C.yaml", s1 + "color_transfer: true\n");
  const std::string base = "name: t\npatients: all\nmethods: [M3]\n";
  write_text(file, base + "scenarios: [S1]\n");
  const std::string off = scenarios::load_sweep(file).config_hash();
  write_text(dir / "S1F.yaml", s1 + "color_transfer: false\n");
  write_text(file, base + "scenarios: [S1F]\n");
  EXPECT_EQ(scenarios::load_sweep(file).config_hash(), off);
  write_text(dir / "S1X.yaml", s1 + "color_transfer: yes please\n");
  write_text(file, base + "scenarios: [S1X]\n");
  EXPECT_NE(
      error_of([&] { scenarios::load_sweep(file); }).find("color_transfer: must be true or false"),
      std::string::npos);
  write_text(file, base + "scenarios: [S1C]\n");
  sweep::SweepOptions o = options_on(dir / "color", dir / "out");
  EXPECT_NE(o.config.config_hash(), off);
  EXPECT_EQ(sweep::run_sweep(o).failed, 0);
  auto rows = reports::read_results(dir / "out" / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  const auto& r = rows[0];
  ASSERT_EQ(r.text("status"), "ok") << r.text("message");
  ASSERT_TRUE(r.number("color_de00_raw_mean") && r.number("color_de00_mean")) << r.text("notes");
  EXPECT_LT(*r.number("color_de00_mean"), *r.number("color_de00_raw_mean"));
  EXPECT_LT(*r.number("color_seam_de00"), *r.number("color_seam_raw_de00"));
  EXPECT_GT(*r.number("color_points"), 10000.0);
  EXPECT_FALSE(r.number("color_interpolated_points"));  // off
  // With the previous framework's closest-point and spherical steps first (about the nipples of
  // breasts.yaml): the lateral points recoloured are counted, the score is still there; and the
  // steps without the transfer are the scenario file's error.
  write_text(dir / "S1I.yaml", s1 + "color_transfer: true\ncolor_interpolation: true\n");
  write_text(dir / "S1J.yaml", s1 + "color_interpolation: true\n");
  write_text(file, base + "scenarios: [S1J]\n");
  EXPECT_NE(error_of([&] {
              scenarios::load_sweep(file);
            }).find("color_interpolation: needs color_transfer: true"),
            std::string::npos);
  write_text(file, base + "scenarios: [S1I]\n");
  sweep::SweepOptions oi = options_on(dir / "color", dir / "outI");
  EXPECT_NE(oi.config.config_hash(), o.config.config_hash());
  EXPECT_EQ(sweep::run_sweep(oi).failed, 0);
  rows = reports::read_results(dir / "outI" / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  ASSERT_TRUE(rows[0].number("color_de00_mean")) << rows[0].text("notes");
  EXPECT_LT(*rows[0].number("color_de00_mean"), *rows[0].number("color_de00_raw_mean"));
  EXPECT_GT(*rows[0].number("color_from_frontal_points"), 1000.0);
  EXPECT_GT(*rows[0].number("color_interpolated_points"), 100.0);
  fs::remove(dir / "color" / "COLOR" / "ground_truth" / "hd" / "frontal.png");
  o.out = dir / "out2";
  EXPECT_EQ(sweep::run_sweep(o).failed, 0);
  rows = reports::read_results(dir / "out2" / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_FALSE(rows[0].number("color_de00_mean"));
  EXPECT_NE(rows[0].text("notes").find("frontal.png"), std::string::npos) << rows[0].text("notes");
}

TEST_F(SweepFile, AnUnknownMethodOrParameterFailsBeforeAnyWork) {
  // A dataset of one patient that is never opened: the configuration fails first.
  io::DatasetInfo info;
  info.name = "never opened";
  info.patients = {"NOBODY"};
  io::write_dataset_info(dir / "dataset", info);
  auto opts = [&] {
    sweep::SweepOptions o;
    o.dataset = dir / "dataset";
    o.out = dir / "out";
    o.config = scenarios::load_sweep(file);
    return o;
  };
  write_text(file, "name: t\npatients: all\nscenarios: [S1]\nmethods: [M3, M9]\n");
  std::string e = error_of([&] { sweep::run_sweep(opts()); });
  EXPECT_NE(e.find(file.string() + ": methods: "), std::string::npos) << e;
  EXPECT_NE(e.find("M9"), std::string::npos) << e;
  write_text(file, std::string(kSweep) + "params: {max_iteratons: 5}\n");
  e = error_of([&] { sweep::run_sweep(opts()); });
  EXPECT_NE(e.find("max_iteratons"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(dir / "out" / "results.csv"));
}

}  // namespace
}  // namespace tb
