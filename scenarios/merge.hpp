#pragma once

// `torsobench merge`: the run folders of a sweep's shards (`sweep --shard I/N`) joined into one
// run folder that `report`, `compare` and `check` read as a single machine's (docs/cluster.md).
//
// Everything is checked before anything is written, and a shard is only read: the shards must
// be the N shards of one sweep (each index once, the same configuration hash, dataset and
// revision), and each shard's results.csv must hold exactly the cells its cells.txt plans,
// every row whole. The merged results.csv is in sweep order; run.yaml, cells.txt, stages.yaml,
// sweep.log and the models (hard links where the file system allows, else copies) follow.

#include <filesystem>
#include <vector>

namespace tb::sweep {

struct MergeOptions {
  std::vector<std::filesystem::path> shards;  // run folders, in any order
  std::filesystem::path out;
  bool fresh = false;  // replace an existing OUT/results.csv
};

struct MergeOutcome {
  int shards = 0;
  int cells = 0;
  int failed = 0;  // rows whose status is not ok
  int models = 0;  // model files linked or copied
  std::filesystem::path results;
};

// Throws, naming the shard, file or cell, on anything that would make the merged run differ
// from a single machine's; nothing is written then.
MergeOutcome merge_runs(const MergeOptions& options);

// The run folders (those with a run.yaml) directly inside `dir`, sorted by name; an error naming
// `dir` when there are none.
std::vector<std::filesystem::path> shard_folders(const std::filesystem::path& dir);

}  // namespace tb::sweep
