#include "scenarios/sweep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstdint>
#include <set>

#include "pipeline/io/hash.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/registration/method.hpp"

namespace tb::scenarios {
namespace {

namespace fs = std::filesystem;

std::vector<std::string> name_list(const YAML::Node& root, const std::string& key,
                                   const fs::path& file) {
  const YAML::Node n = io::require_key(root, key, file);
  if (!n.IsSequence() || n.size() == 0) {
    throw io::DatasetError(file, key + ": must be a non-empty list of names");
  }
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = io::as_string(n[i], key + "[" + std::to_string(i) + "]", file);
    if (!seen.insert(item).second) throw io::DatasetError(file, key + ": '" + item + "' twice");
    out.push_back(item);
  }
  return out;
}

std::map<std::string, double> number_map(const YAML::Node& m, const std::string& key,
                                         const fs::path& file) {
  if (!m.IsMap()) throw io::DatasetError(file, key + ": must be a map of NAME: NUMBER");
  std::map<std::string, double> out;
  for (const auto& kv : m) {
    const std::string name = kv.first.as<std::string>();
    out[name] = io::as_finite_double(kv.second, key + "." + name, file);
  }
  return out;
}

std::string number_text(const std::map<std::string, double>& m) {
  std::string s;
  for (const auto& [k, v] : m) s += k + "=" + io::shortest(v) + ";";
  return s;
}

}  // namespace

std::map<std::string, double> SweepConfig::overrides_for(const std::string& method) const {
  std::map<std::string, double> out = params;
  const auto it = method_params.find(method);
  if (it != method_params.end()) {
    for (const auto& [k, v] : it->second) out[k] = v;
  }
  return out;
}

std::string SweepConfig::canonical_text() const {
  std::string s = "patients:";
  for (const auto& p : patients) s += p + ",";
  s += "\nscenarios:";
  for (const auto& sc : scenarios) {
    s += fmt::format("{}(poses={},segmentation={},wpc={}{}{}{},rpc={}{}{}{}),", sc.name,
                     sc.poses == Source::Manual ? "manual" : "automatic",
                     sc.segmentation == Source::Manual ? "manual" : "automatic", sc.wpc.bilateral,
                     sc.wpc.closing, sc.wpc.grabcut, sc.wpc.outlier_removal, sc.rpc.bilateral,
                     sc.rpc.closing, sc.rpc.grabcut, sc.rpc.outlier_removal);
    if (sc.color_transfer) s += "color_transfer,";  // only when on: older hashes stay
    if (sc.color_interpolation) s += "color_interpolation,";
  }
  s += "\nmethods:";
  for (const auto& m : methods) {
    // A YAML method's chain too, so that editing its file changes the hash. Not method_info():
    // an unknown name is reported later with the sweep file's name, not here.
    std::string definition;
    for (const auto& info : reg::registered_methods()) {
      if (info.name == m) definition = info.definition;
    }
    s += m + "[" + number_text(overrides_for(m)) + "]" +
         (definition.empty() ? "" : "{" + definition + "}") + ",";
  }
  s += "\nprofile:" + profile + "\ncell_time_cap_s:" + io::shortest(cell_time_cap_s) + "\n";
  s += "stages:" + model::stages_text(stages) + "\n";
  if (mesh) s += "mesh:1\n";  // only when on: the hashes of sweeps without it stay as they were
  return s;
}

std::string SweepConfig::config_hash() const {
  const std::string text = canonical_text();
  return fmt::format("{:016x}", io::fnv1a64(text.data(), text.size()));
}

SweepConfig load_sweep(const fs::path& file) {
  const YAML::Node root = io::load_yaml_file(file);
  if (!root.IsMap()) throw io::DatasetError(file, "a sweep must be a YAML map");
  io::reject_unknown_keys(root,
                          {"name", "description", "patients", "scenarios", "methods", "profile",
                           "params", "method_params", "cell_time_cap_s", "stages", "mesh"},
                          file);
  SweepConfig c;
  c.file = file;
  c.name = io::as_string(io::require_key(root, "name", file), "name", file);
  if (root["description"]) c.description = io::as_string(root["description"], "description", file);
  const YAML::Node patients = io::require_key(root, "patients", file);
  if (!(patients.IsScalar() && patients.Scalar() == "all")) {
    c.patients = name_list(root, "patients", file);
  }
  const fs::path dir = file.parent_path();
  for (const auto& name : name_list(root, "scenarios", file)) {
    try {
      // A bare name: the scenario file beside the sweep file, else the built-in one.
      fs::path f = scenario_file(name, dir);
      if (f == dir / (name + ".yaml") && !fs::exists(f))
        f = scenario_file(name, default_scenario_dir());
      c.scenarios.push_back(load_scenario(f));
    } catch (const std::exception& e) {
      throw io::DatasetError(file, "scenarios: '" + name + "': " + e.what());
    }
  }
  c.methods = name_list(root, "methods", file);
  if (root["profile"]) {
    c.profile = io::as_string(root["profile"], "profile", file);
    if (c.profile != "default" && c.profile != "thesis") {
      throw io::DatasetError(file, "profile: '" + c.profile + "' is not one of default, thesis");
    }
  }
  if (root["params"]) c.params = number_map(root["params"], "params", file);
  if (root["method_params"]) {
    const YAML::Node m = root["method_params"];
    if (!m.IsMap())
      throw io::DatasetError(file, "method_params: must be a map METHOD: {NAME: NUMBER}");
    for (const auto& kv : m) {
      const std::string method = kv.first.as<std::string>();
      if (std::find(c.methods.begin(), c.methods.end(), method) == c.methods.end()) {
        throw io::DatasetError(file,
                               "method_params." + method + ": not one of the sweep's methods");
      }
      c.method_params[method] = number_map(kv.second, "method_params." + method, file);
    }
  }
  if (root["cell_time_cap_s"]) {
    c.cell_time_cap_s = io::as_finite_double(root["cell_time_cap_s"], "cell_time_cap_s", file);
    if (c.cell_time_cap_s <= 0.0) throw io::DatasetError(file, "cell_time_cap_s: must be > 0");
  }
  if (root["stages"]) model::apply_stages(root["stages"], file, c.stages);
  if (root["mesh"]) {
    const YAML::Node m = root["mesh"];
    if (!m.IsScalar() || (m.Scalar() != "true" && m.Scalar() != "false"))
      throw io::DatasetError(file, "mesh: must be true or false");
    c.mesh = m.Scalar() == "true";
  }
  return c;
}

fs::path sweep_file(const std::string& name_or_path) {
  return scenario_file(name_or_path, default_scenario_dir());
}

}  // namespace tb::scenarios
