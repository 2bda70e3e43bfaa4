#pragma once

// What every fuzz target shares: a scratch folder for loaders that read files, and the rule that
// a loader may refuse an input only with the project's one error type (a file and a problem).
// Any other exception, a crash, a hang or a leak is a finding.

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "pipeline/io/errors.hpp"

// libFuzzer calls LLVMFuzzerTestOneInput; the regression test (tests/io/test_fuzz_regressions.cpp)
// compiles each target under its own name and replays tests/fuzz/regressions/ through it.
#ifndef TB_FUZZ_ENTRY
#define TB_FUZZ_ENTRY LLVMFuzzerTestOneInput
#endif

namespace tb::fuzz {

// One folder per process, in memory when /dev/shm exists (libFuzzer runs millions of inputs).
// Removed when the process exits normally (a crash leaves it, beside the finding).
inline const std::filesystem::path& scratch() {
  struct Scratch {
    std::filesystem::path dir;
    Scratch() {
      std::error_code ec;
      const std::filesystem::path base = std::filesystem::is_directory("/dev/shm", ec)
                                             ? std::filesystem::path("/dev/shm")
                                             : std::filesystem::temp_directory_path();
      dir = base / ("torsobench_fuzz_" + std::to_string(::getpid()));
      std::filesystem::create_directories(dir);
    }
    ~Scratch() {
      std::error_code ec;
      std::filesystem::remove_all(dir, ec);
    }
  };
  static const Scratch s;
  return s.dir;
}

inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data,
                                         std::size_t size) {
  const std::filesystem::path p = scratch() / name;
  if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

// Targets that serve several readers: the input's first byte picks one of `choices`, the rest
// is the file. False for an empty input.
inline bool take_selector(const std::uint8_t*& data, std::size_t& size, unsigned choices,
                          unsigned& which) {
  if (size == 0) return false;
  which = data[0] % choices;
  ++data;
  --size;
  return true;
}

// Runs a loader on one input. The expected refusal is a DatasetError, or another
// std::runtime_error whose message names the file; anything else that escapes (std::bad_alloc,
// a parser's own exception, std::out_of_range, an error naming no file) is reported and aborts
// so that libFuzzer saves the input.
template <typename F>
void expect_clean_refusal(const std::filesystem::path& file, F&& load) {
  try {
    load();
  } catch (const tb::io::DatasetError&) {
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(file.string()) == std::string::npos) {
      std::fprintf(stderr, "fuzz finding: an error that does not name %s: %s\n",
                   file.string().c_str(), e.what());
      std::abort();
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz finding: an exception other than a file's error escaped: %s\n",
                 e.what());
    std::abort();
  }
}

}  // namespace tb::fuzz
