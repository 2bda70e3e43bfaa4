#include "scenarios/scenario.hpp"

#include <cstdlib>

#include "pipeline/io/yaml_util.hpp"

namespace tb::scenarios {
namespace {

namespace fs = std::filesystem;

Source source_of(const YAML::Node& root, const std::string& key, const fs::path& file) {
  const std::string v = io::as_string(io::require_key(root, key, file), key, file);
  if (v == "manual") return Source::Manual;
  if (v == "automatic") return Source::Automatic;
  throw io::DatasetError(file, key + ": '" + v + "' is not one of manual, automatic");
}

bool flag(const YAML::Node& map, const std::string& key, const std::string& context,
          const fs::path& file) {
  const YAML::Node n = io::require_key(map, key, file, context);
  const std::string v = n.IsScalar() ? n.Scalar() : "";
  if (v == "true") return true;
  if (v == "false") return false;
  throw io::DatasetError(file, context + "." + key + ": '" + v + "' is not true or false");
}

CloudSteps steps(const YAML::Node& root, const std::string& key, const fs::path& file) {
  const YAML::Node m = io::require_key(root, key, file);
  if (!m.IsMap()) throw io::DatasetError(file, key + ": must be a map of the four steps");
  io::reject_unknown_keys(m, {"bilateral", "closing", "grabcut", "outlier_removal"}, file, key);
  CloudSteps s;
  s.bilateral = flag(m, "bilateral", key, file);
  s.closing = flag(m, "closing", key, file);
  s.grabcut = flag(m, "grabcut", key, file);
  s.outlier_removal = flag(m, "outlier_removal", key, file);
  return s;
}

}  // namespace

Scenario load_scenario(const fs::path& file) {
  const YAML::Node root = io::load_yaml_file(file);
  if (!root.IsMap()) throw io::DatasetError(file, "a scenario must be a YAML map");
  io::reject_unknown_keys(root,
                          {"name", "description", "poses", "segmentation", "wpc", "rpc",
                           "color_transfer", "color_interpolation"},
                          file);
  Scenario s;
  s.name = io::as_string(io::require_key(root, "name", file), "name", file);
  if (root["description"]) s.description = io::as_string(root["description"], "description", file);
  s.poses = source_of(root, "poses", file);
  s.segmentation = source_of(root, "segmentation", file);
  s.wpc = steps(root, "wpc", file);
  s.rpc = steps(root, "rpc", file);
  if (const YAML::Node c = root["color_transfer"]) {
    if (!c.IsScalar() || (c.Scalar() != "true" && c.Scalar() != "false"))
      throw io::DatasetError(file, "color_transfer: must be true or false");
    s.color_transfer = c.Scalar() == "true";
  }
  if (const YAML::Node c = root["color_interpolation"]) {
    if (!c.IsScalar() || (c.Scalar() != "true" && c.Scalar() != "false"))
      throw io::DatasetError(file, "color_interpolation: must be true or false");
    s.color_interpolation = c.Scalar() == "true";
    if (s.color_interpolation && !s.color_transfer)
      throw io::DatasetError(file, "color_interpolation: needs color_transfer: true");
  }
  return s;
}

fs::path scenario_file(const std::string& name_or_path, const fs::path& dir) {
  const fs::path p(name_or_path);
  if (p.has_extension() || p.has_parent_path()) return p;
  return dir / (name_or_path + ".yaml");
}

fs::path default_scenario_dir() {
  if (const char* env = std::getenv("TORSOBENCH_SCENARIO_DIR")) return env;
  return TORSOBENCH_SCENARIO_DIR;
}

}  // namespace tb::scenarios
