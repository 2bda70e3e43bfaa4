#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <vector>

#include "commands.hpp"
#include "scenarios/merge.hpp"

namespace tb::app {
namespace {

struct MergeArgs {
  std::string out, from;
  std::vector<std::string> shards;
  bool fresh = false;
};

int run_merge(const MergeArgs& a) {
  sweep::MergeOptions o;
  o.out = a.out;
  o.fresh = a.fresh;
  for (const auto& s : a.shards) o.shards.emplace_back(s);
  if (!a.from.empty())
    for (const auto& s : sweep::shard_folders(a.from)) o.shards.push_back(s);
  if (o.shards.empty())
    throw std::invalid_argument("merge: give the shards' run folders, or --from a folder of them");
  const sweep::MergeOutcome r = sweep::merge_runs(o);
  fmt::print("wrote {} ({} cells from {} shards; {} failed; {} models)\n", r.results.string(),
             r.cells, r.shards, r.failed, r.models);
  return 0;
}

}  // namespace

Runner add_merge_command(CLI::App& app) {
  auto a = std::make_shared<MergeArgs>();
  auto* cmd = app.add_subcommand(
      "merge",
      "Join the run folders of a sweep's shards (sweep --shard I/N) into one run that report, "
      "compare and check read as a single machine's; refuses missing, duplicate or mismatched "
      "shards and cells, and never changes a shard");
  cmd->add_option("--out", a->out, "the merged run folder (created)")->required();
  cmd->add_option("shards", a->shards, "the shards' run folders");
  cmd->add_option("--from", a->from, "a folder whose sub-folders are the shards' run folders");
  cmd->add_flag("--fresh", a->fresh, "replace an existing OUT/results.csv");
  return [a] { return run_merge(*a); };
}

}  // namespace tb::app
