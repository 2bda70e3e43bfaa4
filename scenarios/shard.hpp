#pragma once

// Shards of a sweep (docs/cluster.md): `sweep --shard I/N` runs one of N disjoint parts of the
// sweep's cells, and `merge` joins the N run folders into one run.
//
// The unit of assignment is the (patient, scenario) group, the runner's unit of shared work:
// a group's cells share its views and clouds, a patient's groups its poses and reference. With
// at least as many patients as shards, whole patients go to shards; with fewer, the groups in
// sweep order are cut into N runs of contiguous groups, so each cut splits at most one patient.
// Either way a shard is a contiguous stretch of the sweep's order and the assignment depends
// only on the sweep's patient and scenario lists: the same on any machine.

#include <optional>
#include <string>
#include <vector>

namespace tb::scenarios {

struct Shard {
  int index = 0;  // 0-based
  int count = 1;
  std::string text() const;  // "I/N"
};

// "I/N" with 0 <= I < N; anything else is an error naming `--shard`.
Shard parse_shard(const std::string& text);

// SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT, when set (nullopt when neither is). One
// without the other, or values that are not a shard, are errors naming both variables. The
// array's ids must run 0..N-1 (`sbatch --array=0-<N-1>`).
std::optional<Shard> shard_from_environment();

// The shard (0..count-1) of each group, given each group's patient in sweep order (the
// patient-major order of the runner's queue); every group in exactly one shard, each shard a
// contiguous run of groups.
std::vector<int> assign_shards(const std::vector<std::string>& group_patients, int count);

}  // namespace tb::scenarios
