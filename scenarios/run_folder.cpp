#include "scenarios/run_folder.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/file.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "pipeline/io/hash.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "scenarios/runner.hpp"

namespace tb::sweep::detail {
namespace {

namespace fs = std::filesystem;

std::atomic<int> g_stop_signal{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void on_stop_signal(int sig) {
  if (g_stop_signal.exchange(sig) != 0) _exit(128 + sig);
  static const char kMsg[] =
      "\ninterrupted: finishing the running cells (interrupt again to abandon them)\n";
  const ssize_t ignored = ::write(STDERR_FILENO, kMsg, sizeof kMsg - 1);
  (void)ignored;
}

}  // namespace

StopSignals::StopSignals() {
  g_stop_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
}

int stop_signal() { return g_stop_signal; }

RunLock::RunLock(const fs::path& dir) : file_(dir / ".lock") {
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

RunLock::~RunLock() {
  if (fd_ >= 0) ::close(fd_);
}

std::string now_text() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buf;
}

std::string dataset_hash(const fs::path& dataset) {
  const std::string text = io::read_text_file(dataset / "dataset.yaml");
  return fmt::format("{:016x}", io::fnv1a64(text.data(), text.size()));
}

void require_free_space(const fs::path& out, std::uintmax_t need, bool models,
                        const std::function<std::uintmax_t(const fs::path&)>& free_space) {
  std::uintmax_t free = 0;
  if (free_space) {
    free = free_space(out);
  } else {
    std::error_code ec;
    const fs::space_info space = fs::space(out, ec);
    if (ec) return;  // a file system that cannot say: the writes' own checks remain
    free = space.available;
  }
  if (free >= need) return;
  const auto mb = [](std::uintmax_t b) { return fmt::format("{:.1f} MB", b / 1e6); };
  throw std::runtime_error(out.string() + ": only " + mb(free) + " free on its disk, and one " +
                           "patient's " + (models ? "models need" : "rows need") + " about " +
                           mb(need) +
                           (models ? " (free some space, choose another --out, or pass --no-models)"
                                   : " (free some space or choose another --out)"));
}

}  // namespace tb::sweep::detail

namespace tb::sweep {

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

}  // namespace tb::sweep
