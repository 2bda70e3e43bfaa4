#pragma once

// The sweep runner: patients x scenarios x methods, each cell a row of results.csv.
//
// Work is shared as docs/architecture.md ("One cell, start to finish") says: per patient, pose
// selection, the segmentation evaluation and the reference scan once; per (patient, scenario) the
// views and their clouds once; per cell the registration, the model and its evaluation. Groups run
// in parallel on `jobs` workers.
//
// Nothing finished is lost: every finished cell is appended to OUT/results.csv as one line and
// flushed at once, so a killed sweep keeps every cell it finished, and `resume` computes only the
// missing ones. A broken patient, scenario or cell becomes failed rows with the message (the
// loader's, for a file that cannot be read); the others go on. At the end results.csv is
// rewritten in sweep order, so a resumed run's file equals an uninterrupted one's, timings aside.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "pipeline/model/reconstruct.hpp"
#include "scenarios/shard.hpp"
#include "scenarios/sweep.hpp"

namespace tb::sweep {

struct Progress {
  int done = 0, total = 0;  // cells of this sweep, with the ones resumed
  std::string cell;         // patient/scenario/method just finished
  std::string status;       // its status
  double cell_seconds = 0.0;
  double eta_seconds = -1.0;  // -1: unknown yet
};

struct SweepOptions {
  std::filesystem::path dataset, out;
  scenarios::SweepConfig config;
  int jobs = 1;
  bool resume = false;      // keep OUT/results.csv's rows, compute the missing cells
  bool fresh = false;       // replace an existing OUT/results.csv
  bool save_models = true;  // OUT/models/<patient>/<scenario>_<method>.ply
  // One shard of the sweep (scenarios/shard.hpp): only its cells are planned, run.yaml says
  // which, and OUT/cells.txt lists them for `merge`. Resuming needs the same shard.
  std::optional<scenarios::Shard> shard;
  std::function<void(const Progress&)> on_progress;  // called under a lock, in finish order
  std::function<void(const std::string&)> on_log;    // every log line (also in OUT/sweep.log)
  // Free bytes on OUT's disk (default: std::filesystem::space); the sweep refuses to start when
  // they cannot hold one patient's models (estimated_patient_bytes).
  std::function<std::uintmax_t(const std::filesystem::path&)> free_space;
};

// What one patient's outputs take, for the free-space check: with models, every cell's merged
// model (three views of a torso covering ~30 % of a `frame` of pixels, 15 bytes a point in
// binary PLY: xyz float and RGB); without, its rows (8 KB a cell is generous).
std::uintmax_t estimated_patient_bytes(int cells_per_patient, bool models, int frame_pixels);

struct SweepOutcome {
  int cells = 0;     // planned (a shard's own)
  int resumed = 0;   // found finished in results.csv
  int computed = 0;  // computed now
  int failed = 0;    // rows with a status other than ok, resumed ones included
  double seconds = 0.0;
  std::filesystem::path results;
  // SIGINT or SIGTERM stopped the run (0: it completed); the rows written are whole, and a
  // --resume finishes the rest.
  int interrupted_by = 0;
};

// Throws (before any work) on a bad configuration: an unknown method or parameter (naming the
// sweep file), an unknown patient, an existing results.csv without resume/fresh, or one made
// with another configuration.
SweepOutcome run_sweep(const SweepOptions& options);

// `git describe --always --dirty` of the source tree, or TORSOBENCH_GIT_REVISION, or "unknown".
std::string git_revision();

}  // namespace tb::sweep
