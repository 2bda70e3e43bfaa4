#pragma once

// A scenario (thesis table 5.3): where poses and segmentation come from, and which 3D data
// generation steps (§4.4) run on the whole-view clouds wPC and on the registration clouds rPC.
// Parsed from scenarios/S*.yaml into this struct; an unknown key or value is an error naming the
// file and the key.

#include <filesystem>
#include <string>

namespace tb::scenarios {

enum class Source { Manual, Automatic };

struct CloudSteps {
  bool bilateral = false;
  bool closing = false;
  bool grabcut = false;
  bool outlier_removal = false;
};

struct Scenario {
  std::string name;
  std::string description;
  Source poses = Source::Automatic;
  Source segmentation = Source::Automatic;
  CloudSteps wpc, rpc;
};

Scenario load_scenario(const std::filesystem::path& file);

// `name_or_path`: a YAML file, or a name looked up as <dir>/<name>.yaml.
std::filesystem::path scenario_file(const std::string& name_or_path,
                                    const std::filesystem::path& dir);

// The repository's scenarios/ folder, as built in (TORSOBENCH_SCENARIO_DIR overrides it).
std::filesystem::path default_scenario_dir();

}  // namespace tb::scenarios
