#pragma once

// The options several subcommands share, declared once so that they read alike everywhere.

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace tb::app {

// --method (repeatable), --profile and --param, as reconstruct, bench-pairs and basins take
// them; `method_help` says what the command does with several (method_config.hpp reads them).
inline void add_method_options(CLI::App* cmd, std::vector<std::string>& methods,
                               std::string& profile, std::vector<std::string>& params,
                               const std::string& method_help, bool required) {
  CLI::Option* m = cmd->add_option("--method", methods, method_help);
  if (required)
    m->required();
  else
    m->capture_default_str();
  cmd->add_option("--profile", profile, "parameter profile")
      ->capture_default_str()
      ->check(CLI::IsMember({"default", "thesis"}));
  cmd->add_option("--param", params,
                  "override a parameter, NAME=NUMBER for each method that takes it, "
                  "METHOD:NAME=NUMBER for one method (repeatable)");
}

// --stages FILE: a YAML file whose `stages:` map sets `what` (the keys of `torsobench stages`),
// then `more`, when given.
inline void add_stages_option(CLI::App* cmd, std::string& stages, const std::string& what,
                              const std::string& more = "") {
  cmd->add_option("--stages", stages,
                  "YAML file whose `stages:` map sets " + what +
                      " (the keys of `torsobench stages`)" + (more.empty() ? "" : "; " + more));
}

}  // namespace tb::app
