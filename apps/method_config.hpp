#pragma once

// The method configuration of the subcommands that take --profile and --param (reconstruct,
// bench-pairs).

#include <stdexcept>
#include <string>
#include <vector>

#include "pipeline/io/yaml_util.hpp"
#include "pipeline/registration/method.hpp"

namespace tb::app {

// `profile` and each `--param NAME=NUMBER` as an override; a malformed one is a usage error.
inline reg::MethodConfig method_config(const std::string& profile,
                                       const std::vector<std::string>& params) {
  reg::MethodConfig config;
  config.profile = profile;
  for (const auto& kv : params) {
    const auto eq = kv.find('=');
    double value = 0.0;
    if (eq == std::string::npos || !io::parse_number(kv.substr(eq + 1), value))
      throw std::invalid_argument("--param " + kv + ": expected NAME=NUMBER");
    config.overrides[kv.substr(0, eq)] = value;
  }
  return config;
}

}  // namespace tb::app
