#pragma once

// A sweep definition (scenarios/thesis.yaml, scenarios/ci.yaml): which patients, scenarios and
// methods the runner crosses, the method profile and parameter overrides, the per-cell cap and
// the stages' parameters.
// Parsed into this struct and validated at the edge: an unknown key or a bad value is an error
// naming the file and the key. Method and parameter names are checked against the registry by
// the runner, before any work, with the file named.

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "pipeline/model/reconstruct.hpp"
#include "scenarios/scenario.hpp"

namespace tb::scenarios {

struct SweepConfig {
  std::filesystem::path file;  // where it was read from
  std::string name;
  std::string description;
  std::vector<std::string> patients;     // empty: every patient of the dataset (`patients: all`)
  std::vector<Scenario> scenarios;       // in sweep order, read from their files
  std::vector<std::string> methods;      // registry names, in sweep order
  std::string profile = "default";       // default | thesis
  std::map<std::string, double> params;  // parameter overrides for every method
  std::map<std::string, std::map<std::string, double>> method_params;  // per method, on top
  // Wall-clock cap of one cell's registration: each of its two lateral views gets half of it as
  // the method's time_cap_s, so no cell can hang the sweep.
  double cell_time_cap_s = 120.0;
  // Every stage parameter (`stages:`, pipeline/model/stage_options.hpp), for every scenario.
  model::ReconstructOptions stages;
  // `mesh: true`: every model is also meshed (pipeline/surface) and the mesh measured.
  bool mesh = false;

  // The parameter overrides one method runs with (`params`, then its `method_params`).
  std::map<std::string, double> overrides_for(const std::string& method) const;
  // A canonical text of everything that decides the results (scenarios' contents included);
  // its FNV-1a hash is the run's configuration hash.
  std::string canonical_text() const;
  std::string config_hash() const;  // 16 hex digits
};

// Scenario names are looked up as <dir of the sweep file>/<name>.yaml (or given as paths).
SweepConfig load_sweep(const std::filesystem::path& file);

// `name_or_path`: a YAML file, or a sweep name looked up in default_scenario_dir().
std::filesystem::path sweep_file(const std::string& name_or_path);

}  // namespace tb::scenarios
