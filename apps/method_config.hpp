#pragma once

// The method configuration of the subcommands that take --profile and --param (reconstruct,
// bench-pairs, basins).

#include <algorithm>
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

// The configuration of method `name` from `config`: NAME=V overrides go to it when it takes NAME,
// METHOD:NAME=V ones when METHOD is `name`.
inline reg::MethodConfig config_for(const std::string& name, const reg::MethodConfig& config) {
  reg::MethodConfig c;
  c.profile = config.profile;
  const auto& specs = reg::method_info(name).params;
  for (const auto& [key, value] : config.overrides) {
    const auto colon = key.find(':');
    if (colon != std::string::npos) {
      if (key.substr(0, colon) == name) c.overrides[key.substr(colon + 1)] = value;
      continue;
    }
    if (std::any_of(specs.begin(), specs.end(),
                    [&](const reg::ParamSpec& s) { return s.name == key; }))
      c.overrides[key] = value;
  }
  return c;
}

// A NAME=V that none of `methods` takes is a typo, not a parameter to drop silently.
inline void require_params_taken(const std::vector<std::string>& methods,
                                 const reg::MethodConfig& config) {
  for (const auto& [key, value] : config.overrides) {
    if (key.find(':') != std::string::npos) continue;
    const bool taken = std::any_of(methods.begin(), methods.end(), [&](const std::string& m) {
      const auto& specs = reg::method_info(m).params;
      return std::any_of(specs.begin(), specs.end(),
                         [&](const reg::ParamSpec& s) { return s.name == key; });
    });
    if (!taken)
      throw std::invalid_argument("--param " + key + ": none of the methods takes it (see " +
                                  "`torsobench methods`)");
  }
}

}  // namespace tb::app
