#pragma once

// Runs the torsobench executable under test (TORSOBENCH_CLI, a compile definition of test_io)
// with `args`, collecting stdout and stderr; returns the wait status.

#include <sys/wait.h>

#include <cstdio>
#include <string>

namespace tb::testing {

inline int run_cli(const std::string& args, std::string& output) {
  const std::string cmd = std::string(TORSOBENCH_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  while (fgets(buf, sizeof(buf), pipe)) output += buf;
  return pclose(pipe);
}

}  // namespace tb::testing
