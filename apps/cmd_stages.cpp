#include <fmt/format.h>

#include "commands.hpp"
#include "pipeline/model/stage_options.hpp"

namespace tb::app {
namespace {

struct StagesArgs {
  std::string stages;  // a YAML file with `stages:`; its values are listed instead
  bool yaml = false;
};

int run_stages(const StagesArgs& a) {
  const model::ReconstructOptions o =
      a.stages.empty() ? model::ReconstructOptions{} : model::load_stages_file(a.stages);
  const std::vector<model::StageKey> keys = model::stage_keys(o);
  if (a.yaml) {
    // A complete `stages:` map to copy and edit.
    fmt::print("{}", model::stages_yaml(o));
    return 0;
  }
  fmt::print("{:<48} {:<20} {}\n", "key (under stages:)", "value", "type");
  for (const auto& k : keys) fmt::print("{:<48} {:<20} {}\n", k.key, k.value, k.type);
  fmt::print("\nmeaning of each key: docs/stages.md\n");
  return 0;
}

}  // namespace

Runner add_stages_command(CLI::App& app) {
  auto a = std::make_shared<StagesArgs>();
  auto* cmd = app.add_subcommand(
      "stages",
      "List every stage parameter (pairing, poses, segmentation, filters, pre-rotation, coarse "
      "registration) that a `stages:` map in a sweep file or a --stages file sets, with its value");
  cmd->add_option("--stages", a->stages, "show the values this YAML file's `stages:` map gives");
  cmd->add_flag("--yaml", a->yaml, "print them as a complete `stages:` map");
  return [a] { return run_stages(*a); };
}

}  // namespace tb::app
