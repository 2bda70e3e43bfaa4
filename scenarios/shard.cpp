#include "scenarios/shard.hpp"

#include <cstdlib>
#include <stdexcept>

namespace tb::scenarios {
namespace {

// A whole non-negative decimal number, or nullopt.
std::optional<long> whole_number(const std::string& s) {
  if (s.empty() || s.size() > 9) return std::nullopt;
  for (const char c : s)
    if (c < '0' || c > '9') return std::nullopt;
  return std::strtol(s.c_str(), nullptr, 10);
}

}  // namespace

std::string Shard::text() const { return std::to_string(index) + "/" + std::to_string(count); }

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("--shard '" + text + "': " + why);
  };
  if (slash == std::string::npos)
    throw bad("expected I/N, the 0-based shard I of N shards (e.g. 0/4)");
  const auto i = whole_number(text.substr(0, slash));
  const auto n = whole_number(text.substr(slash + 1));
  if (!i || !n) throw bad("expected I/N with I and N whole numbers (e.g. 0/4)");
  if (*n < 1) throw bad("N, the number of shards, must be at least 1");
  if (*i >= *n)
    throw bad("I is 0-based and must be below N (the shards of " + std::to_string(*n) + " are 0/" +
              std::to_string(*n) + " to " + std::to_string(*n - 1) + "/" + std::to_string(*n) +
              ")");
  return Shard{static_cast<int>(*i), static_cast<int>(*n)};
}

std::optional<Shard> shard_from_environment() {
  const char* id = std::getenv("SLURM_ARRAY_TASK_ID");
  const char* count = std::getenv("SLURM_ARRAY_TASK_COUNT");
  if (!id && !count) return std::nullopt;
  const std::string both = "SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT";
  if (!id || !count)
    throw std::invalid_argument(std::string(id ? "SLURM_ARRAY_TASK_ID" : "SLURM_ARRAY_TASK_COUNT") +
                                " is set but not " +
                                (id ? "SLURM_ARRAY_TASK_COUNT" : "SLURM_ARRAY_TASK_ID") + ": " +
                                both + " name the shard together (or pass --shard I/N)");
  try {
    return parse_shard(std::string(id) + "/" + count);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(both + " (" + id + ", " + count +
                                ") are not a shard: the array's ids must run 0..N-1 " +
                                "(sbatch --array=0-<N-1>), or pass --shard I/N; " + e.what());
  }
}

std::vector<int> assign_shards(const std::vector<std::string>& group_patients, int count) {
  if (count < 1) throw std::invalid_argument("assign_shards: count must be at least 1");
  // The patient's ordinal for each group (groups of a patient are adjacent in sweep order).
  std::vector<long> ordinal(group_patients.size());
  long patients = 0;
  for (std::size_t g = 0; g < group_patients.size(); ++g) {
    if (g == 0 || group_patients[g] != group_patients[g - 1]) ++patients;
    ordinal[g] = patients - 1;
  }
  const auto n = static_cast<long>(count);
  const auto groups = static_cast<long>(group_patients.size());
  std::vector<int> shard(group_patients.size());
  for (std::size_t g = 0; g < group_patients.size(); ++g) {
    const long s = patients >= n ? ordinal[g] * n / patients : static_cast<long>(g) * n / groups;
    shard[g] = static_cast<int>(s);
  }
  return shard;
}

}  // namespace tb::scenarios
