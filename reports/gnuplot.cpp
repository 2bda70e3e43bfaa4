#include "reports/gnuplot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

extern char** environ;

namespace tb::reports {
namespace fs = std::filesystem;

namespace {

// Runs gnuplot with `args` (no shell: paths are passed as they are), its stderr into `log`.
// Returns the exit status, -1 when it could not be started.
int run_gnuplot(const std::vector<std::string>& args, const fs::path& log) {
  std::vector<char*> argv;
  std::vector<std::string> copy = args;
  copy.insert(copy.begin(), "gnuplot");
  for (auto& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  if (log.empty()) {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  } else {
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, log.c_str(),
                                     O_WRONLY | O_CREAT | O_TRUNC, 0644);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return -1;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

bool gnuplot_available() {
  static const bool available = run_gnuplot({"--version"}, {}) == 0;
  return available;
}

std::string gnuplot_quote(const std::string& text) {
  std::string out;
  for (const char c : text) {
    if (c == '\\' || c == '"') out += '\\';
    out += c;
  }
  return out;
}

void render_gnuplot(const fs::path& stem, const std::string& script, int width_px, int height_px) {
  const fs::path gp = fs::path(stem).replace_extension(".gp");
  {
    std::ofstream o(gp, std::ios::binary | std::ios::trunc);
    o << script;
    if (!o) throw std::runtime_error(gp.string() + ": cannot write the figure's script");
  }
  const fs::path log = fs::path(stem).replace_extension(".gnuplot.log");
  // PDF sizes are in inches: the PNG's pixels at 100 per inch.
  const std::string font = "font \"sans,11\"";
  const struct {
    const char* ext;
    std::string terminal;
  } outputs[] = {
      {".png", fmt::format("pngcairo size {},{} {} noenhanced", width_px, height_px, font)},
      {".svg", fmt::format("svg size {},{} {} noenhanced background rgb \"white\"", width_px,
                           height_px, font)},
      {".pdf", fmt::format("pdfcairo size {:.2f}in,{:.2f}in {} noenhanced", width_px / 100.0,
                           height_px / 100.0, font)},
  };
  for (const auto& out : outputs) {
    const fs::path file = fs::path(stem).replace_extension(out.ext);
    const std::string setup =
        "set terminal " + out.terminal + "; set output \"" + gnuplot_quote(file.string()) + "\"";
    const int rc = run_gnuplot({"-e", setup, gp.string()}, log);
    if (rc != 0) {
      std::ifstream in(log);
      std::stringstream msg;
      msg << in.rdbuf();
      std::string text = msg.str();
      if (text.size() > 400) text = text.substr(0, 400) + "...";
      throw std::runtime_error(gp.string() + ": gnuplot " +
                               (rc < 0 ? std::string("could not be run")
                                       : "failed (exit " + std::to_string(rc) + "): " + text));
    }
  }
  std::error_code ec;
  fs::remove(log, ec);
}

}  // namespace tb::reports
