#pragma once

// What keeps a run folder whole: one writer at a time (RunLock), a first SIGINT or SIGTERM that
// lets the running cells finish (StopSignals), and the stamps its manifest carries. Internal to
// the runner.

#include <signal.h>

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

namespace tb::sweep::detail {

// SIGINT / SIGTERM during a sweep: the first one lets the running cells finish (their rows are
// written) and starts no other; a second one abandons them at once (_exit). Either way every row
// in results.csv is a whole line, and --resume continues the run.
// While a StopSignals lives, stop_signal() is the first signal received (0: none).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ = {};
  struct sigaction old_term_ = {};
};
int stop_signal();

// One writer per run folder: an exclusive flock on OUT/.lock, held for the sweep's life (the
// kernel drops it when the process ends, however it ends). A second sweep on the folder is
// refused, naming the holder's pid, before it touches results.csv.
class RunLock {
 public:
  explicit RunLock(const std::filesystem::path& dir);
  ~RunLock();
  RunLock(const RunLock&) = delete;
  RunLock& operator=(const RunLock&) = delete;

 private:
  std::filesystem::path file_;
  int fd_ = -1;
};

// Now in UTC, ISO 8601 (2026-01-31T12:00:00Z).
std::string now_text();

// dataset.yaml's fingerprint: shards merged into one run must have read the same dataset, which
// may sit at another path on each machine.
std::string dataset_hash(const std::filesystem::path& dataset);

// Refuses, naming both numbers, an `out` whose disk has less free space than `need` bytes (one
// patient's outputs; `models`: they include the models). `free_space` replaces the file system's
// answer (tests); a file system that cannot say is let through.
void require_free_space(
    const std::filesystem::path& out, std::uintmax_t need, bool models,
    const std::function<std::uintmax_t(const std::filesystem::path&)>& free_space);

}  // namespace tb::sweep::detail
