#pragma once

// A scenario file (thesis table 5.3), parsed from scenarios/S*.yaml into model::Scenario; an
// unknown key or value is an error naming the file and the key.

#include <filesystem>
#include <string>

#include "pipeline/model/scenario.hpp"

namespace tb::scenarios {

// The types live with the pipeline that runs them; the names stay here for the runner's callers.
using model::CloudSteps;
using model::Scenario;
using model::Source;

Scenario load_scenario(const std::filesystem::path& file);

// `name_or_path`: a YAML file, or a name looked up as <dir>/<name>.yaml.
std::filesystem::path scenario_file(const std::string& name_or_path,
                                    const std::filesystem::path& dir);

// The repository's scenarios/ folder, as built in (TORSOBENCH_SCENARIO_DIR overrides it).
std::filesystem::path default_scenario_dir();

}  // namespace tb::scenarios
