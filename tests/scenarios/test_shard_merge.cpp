// Shards of a sweep (scenarios/shard.hpp) and their merge (scenarios/merge.hpp): the assignment's
// guarantees, the flag's and the environment's errors, and every refusal of `merge` on shard
// folders made by hand (a missing cell, a duplicate, two configurations, a torn row, a missing
// or repeated shard), each one line and exit 1 from the command line, leaving the shards as they
// were.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <fstream>
#include <map>
#include <set>

#include "reports/results.hpp"
#include "scenarios/merge.hpp"
#include "scenarios/shard.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/run_cli.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb {
namespace {

namespace fs = std::filesystem;
using tb::testing::error_of;

std::vector<std::string> groups_of(int patients, int scenarios) {
  std::vector<std::string> g;
  for (int p = 0; p < patients; ++p)
    for (int s = 0; s < scenarios; ++s) g.push_back("P" + std::to_string(p));
  return g;
}

TEST(Shard, EveryGroupInOneContiguousShardAndWholePatientsWhenThereAreEnough) {
  for (const int patients : {1, 2, 3, 7, 23}) {
    for (const int count : {1, 2, 3, 4, 8}) {
      const auto groups = groups_of(patients, 4);
      const std::vector<int> s = scenarios::assign_shards(groups, count);
      ASSERT_EQ(s.size(), groups.size());
      std::map<int, int> per_shard;
      for (std::size_t g = 0; g < s.size(); ++g) {
        ASSERT_GE(s[g], 0);
        ASSERT_LT(s[g], count);
        if (g > 0) EXPECT_GE(s[g], s[g - 1]) << "shards are contiguous runs of the sweep order";
        ++per_shard[s[g]];
      }
      std::map<std::string, std::set<int>> shards_of_patient;
      for (std::size_t g = 0; g < s.size(); ++g) shards_of_patient[groups[g]].insert(s[g]);
      for (const auto& [patient, in] : shards_of_patient) {
        if (patients >= count) {
          EXPECT_EQ(in.size(), 1u)
              << patient << " split with " << patients << " patients in " << count << " shards";
        } else {
          // Fewer patients than shards: a cut splits at most one patient, so a patient spans
          // at most ceil(count / patients) + 1 shards.
          EXPECT_LE(in.size(), static_cast<std::size_t>((count + patients - 1) / patients + 1));
        }
      }
      // Balanced: no shard holds more than one patient's (or one group's) share over another.
      if (static_cast<int>(groups.size()) >= count) {
        int lo = 1 << 30, hi = 0;
        for (int k = 0; k < count; ++k) {
          lo = std::min(lo, per_shard[k]);
          hi = std::max(hi, per_shard[k]);
        }
        EXPECT_LE(hi - lo, patients >= count ? 4 : 1) << patients << " patients, " << count;
      }
    }
  }
  // The same lists give the same assignment: it depends on nothing else.
  EXPECT_EQ(scenarios::assign_shards(groups_of(3, 4), 4),
            (std::vector<int>{0, 0, 0, 1, 1, 1, 2, 2, 2, 3, 3, 3}));
  EXPECT_EQ(scenarios::assign_shards(groups_of(7, 4), 2)[4 * 3], 0);  // patient 3 of 7: shard 0
  EXPECT_EQ(scenarios::assign_shards(groups_of(7, 4), 2)[4 * 4], 1);
}

TEST(Shard, BadFlagsAndEnvironmentAreErrorsNamingThem) {
  EXPECT_EQ(scenarios::parse_shard("2/4").text(), "2/4");
  for (const char* bad : {"4/4", "1/0", "x", "1", "-1/4", "1/4/2", "1/", "/4", "a/b"}) {
    const std::string e = error_of([&] { scenarios::parse_shard(bad); });
    EXPECT_EQ(e.rfind("--shard '" + std::string(bad) + "'", 0), 0u) << bad << " -> " << e;
  }
  EXPECT_NE(error_of([] { scenarios::parse_shard("4/4"); }).find("below N"), std::string::npos);
  EXPECT_NE(error_of([] { scenarios::parse_shard("1/0"); }).find("at least 1"), std::string::npos);

  unsetenv("SLURM_ARRAY_TASK_ID");
  unsetenv("SLURM_ARRAY_TASK_COUNT");
  EXPECT_FALSE(scenarios::shard_from_environment());
  setenv("SLURM_ARRAY_TASK_ID", "1", 1);
  std::string e = error_of([] { scenarios::shard_from_environment(); });
  EXPECT_NE(e.find("SLURM_ARRAY_TASK_ID"), std::string::npos) << e;
  EXPECT_NE(e.find("SLURM_ARRAY_TASK_COUNT"), std::string::npos) << e;
  setenv("SLURM_ARRAY_TASK_COUNT", "4", 1);
  EXPECT_EQ(scenarios::shard_from_environment()->text(), "1/4");
  setenv("SLURM_ARRAY_TASK_ID", "4", 1);  // an array of ids 1-4 rather than 0-3
  e = error_of([] { scenarios::shard_from_environment(); });
  EXPECT_NE(e.find("SLURM_ARRAY_TASK_ID and SLURM_ARRAY_TASK_COUNT"), std::string::npos) << e;
  EXPECT_NE(e.find("--array=0-"), std::string::npos) << e;
  unsetenv("SLURM_ARRAY_TASK_ID");
  e = error_of([] { scenarios::shard_from_environment(); });
  EXPECT_NE(e.find("SLURM_ARRAY_TASK_COUNT is set but not SLURM_ARRAY_TASK_ID"), std::string::npos)
      << e;
  unsetenv("SLURM_ARRAY_TASK_COUNT");
  // From the command line a bad --shard is a usage error (exit 2) naming the flag, before any
  // dataset is opened.
  for (const char* bad : {"4/4", "1/0", "x"}) {
    std::string out;
    const int status = tb::testing::run_cli(
        std::string("sweep --dataset /nonexistent --out /nonexistent --shard ") + bad, out);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << bad << ": " << out;
    EXPECT_EQ(out.rfind("--shard: '" + std::string(bad) + "': ", 0), 0u) << out;
  }
}

// Shard run folders written by hand, as a sweep writes them.
struct MergeTest : ::testing::Test {
  tb::testing::TempDir dir{"torsobench_merge"};

  static reports::ResultRow row(const std::string& key, const std::string& hash = "h1") {
    reports::ResultRow r;
    const auto a = key.find('/'), b = key.rfind('/');
    r.set("patient", key.substr(0, a));
    r.set("scenario", key.substr(a + 1, b - a - 1));
    r.set("method", key.substr(b + 1));
    r.set("status", std::string("ok"));
    r.set("config_hash", hash);
    r.set("git_revision", std::string("abc"));
    r.set("mean_ref_to_model_mm", 1.5);
    return r;
  }
  // Shard `shard` (I/N) planning `cells`, with results for `done` (default: all of them).
  fs::path shard(const std::string& name, const std::string& shard,
                 const std::vector<std::string>& cells,
                 std::optional<std::vector<std::string>> done = std::nullopt,
                 const std::string& hash = "h1") {
    const fs::path d = dir / "shards" / name;
    fs::create_directories(d / "models" / "P0");
    std::ofstream(d / "run.yaml") << "format: torsobench-run/1\nsweep: \"t\"\ndataset_name: \"d\"\n"
                                  << "dataset_hash: 00ff\nconfig_hash: " << hash
                                  << "\ngit_revision: \"abc\"\njobs: 1\nstarted: 2026-01-0"
                                  << shard[0] << "T00:00:00Z\ncells: " << cells.size()
                                  << "\nshard: " << shard << "\n";
    std::ofstream txt(d / "cells.txt");
    for (const auto& c : cells) txt << c << "\n";
    std::vector<reports::ResultRow> rows;
    for (const auto& c : done.value_or(cells)) rows.push_back(row(c, hash));
    reports::write_results(d / "results.csv", rows);
    std::ofstream(d / "models" / "P0" / (name + ".ply")) << "ply " << name;
    std::ofstream(d / "sweep.log") << "log of " << name << "\n";
    return d;
  }
  // Every file's bytes under the shards' folder, to show merge changed none.
  std::map<std::string, std::string> snapshot() const {
    std::map<std::string, std::string> m;
    for (const auto& e : fs::recursive_directory_iterator(dir / "shards")) {
      if (!e.is_regular_file()) continue;
      std::ifstream in(e.path(), std::ios::binary);
      m[e.path().string()] =
          std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    }
    return m;
  }
  // The library's message; the command line says the same in one line and exits 1.
  std::string merge_error(const std::vector<fs::path>& shards) {
    const auto before = snapshot();
    const std::string e = error_of([&] { sweep::merge_runs({shards, dir / "merged", false}); });
    std::string args = "merge --out " + (dir / "merged").string(), out;
    for (const auto& s : shards) args += " " + s.string();
    const int status = tb::testing::run_cli(args, out);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 1) << out;
    EXPECT_EQ(out, "error: " + e + "\n");
    EXPECT_EQ(snapshot(), before) << "merge changed a shard";
    EXPECT_FALSE(fs::exists(dir / "merged" / "results.csv")) << "merge wrote after refusing";
    return e;
  }
};

const std::vector<std::string> kA = {"P0/S1/M3", "P0/S1/M4"};
const std::vector<std::string> kB = {"P0/S2/M3", "P0/S2/M4"};

TEST_F(MergeTest, TwoShardsJoinInSweepOrderWithTheirModelsAndNothingOfTheShardsChanges) {
  const fs::path b = shard("b", "1/2", kB);
  const fs::path a = shard("a", "0/2", kA);
  const auto before = snapshot();
  const sweep::MergeOutcome r = sweep::merge_runs({{b, a}, dir / "merged", false});
  EXPECT_EQ(snapshot(), before);
  EXPECT_EQ(r.cells, 4);
  EXPECT_EQ(r.shards, 2);
  EXPECT_EQ(r.models, 2);
  const auto run = reports::load_run_results(dir / "merged");
  ASSERT_EQ(run.rows.size(), 4u);
  EXPECT_EQ(run.rows[0].key(), "P0/S1/M3");
  EXPECT_EQ(run.rows[3].key(), "P0/S2/M4");
  EXPECT_EQ(run.manifest.at("cells"), "4");
  EXPECT_EQ(run.manifest.at("config_hash"), "h1");
  EXPECT_EQ(run.manifest.at("started"), "2026-01-00T00:00:00Z");  // the earliest shard's
  EXPECT_EQ(run.manifest.count("shard"), 0u);  // the merged run is the whole sweep
  EXPECT_TRUE(fs::exists(dir / "merged" / "models" / "P0" / "a.ply"));
  EXPECT_TRUE(fs::exists(dir / "merged" / "models" / "P0" / "b.ply"));
  // A second merge into the same folder needs --fresh; with it, the same result.
  EXPECT_NE(error_of([&] {
              sweep::merge_runs({{a, b}, dir / "merged", false});
            }).find("--fresh"),
            std::string::npos);
  EXPECT_EQ(sweep::merge_runs({{a, b}, dir / "merged", true}).cells, 4);
  EXPECT_EQ(sweep::shard_folders(dir / "shards"), (std::vector<fs::path>{a, b}));
}

TEST_F(MergeTest, AMissingCellIsRefusedNamingTheCellAndTheFile) {
  const fs::path a = shard("a", "0/2", kA, std::vector<std::string>{"P0/S1/M3"});
  const fs::path b = shard("b", "1/2", kB);
  const std::string e = merge_error({a, b});
  EXPECT_NE(e.find((a / "results.csv").string()), std::string::npos) << e;
  EXPECT_NE(e.find("P0/S1/M4"), std::string::npos) << e;
  EXPECT_NE(e.find("resume"), std::string::npos) << e;
}

TEST_F(MergeTest, ACellInTwoShardsIsRefusedNamingTheCellAndBothFiles) {
  const fs::path a = shard("a", "0/2", kA);
  const fs::path b = shard("b", "1/2", {"P0/S1/M4", "P0/S2/M3"});
  const std::string e = merge_error({a, b});
  EXPECT_NE(e.find("cell P0/S1/M4 is in the shards twice"), std::string::npos) << e;
  EXPECT_NE(e.find((a / "results.csv").string()), std::string::npos) << e;
  EXPECT_NE(e.find((b / "results.csv").string()), std::string::npos) << e;
}

TEST_F(MergeTest, ShardsOfTwoConfigurationsAreRefusedNamingBothRunFiles) {
  const fs::path a = shard("a", "0/2", kA);
  const fs::path b = shard("b", "1/2", kB, std::nullopt, "h2");
  const std::string e = merge_error({a, b});
  EXPECT_NE(e.find("config_hash"), std::string::npos) << e;
  EXPECT_NE(e.find((a / "run.yaml").string()), std::string::npos) << e;
  EXPECT_NE(e.find((b / "run.yaml").string() + " has h2"), std::string::npos) << e;
}

TEST_F(MergeTest, ATornRowIsRefusedNamingTheFileAndLine) {
  const fs::path a = shard("a", "0/2", kA);
  const fs::path b = shard("b", "1/2", kB);
  {
    // A shard killed in the middle of its last row.
    std::ifstream in(b / "results.csv", std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text.resize(text.size() - 20);
    std::ofstream(b / "results.csv", std::ios::binary) << text;
  }
  const std::string e = merge_error({a, b});
  EXPECT_NE(e.find((b / "results.csv").string() + ": line 3 is a torn row"), std::string::npos)
      << e;
}

TEST_F(MergeTest, ShardsThatDoNotAddUpToTheSweepAreRefused) {
  // Each shard's plan is whole, but together they are not the sweep its run.yaml describes.
  const fs::path a = shard("a", "0/2", kA);
  const fs::path b = shard("b", "1/2", kB);
  std::ofstream(a / "run.yaml", std::ios::app) << "sweep_cells: 6\n";
  const std::string e = merge_error({a, b});
  EXPECT_NE(e.find("the shards plan 4 cells"), std::string::npos) << e;
  EXPECT_NE(e.find((a / "run.yaml").string() + " says the sweep has 6"), std::string::npos) << e;
}

TEST_F(MergeTest, AMissingOrRepeatedShardAndAnOutInsideAShardAreRefused) {
  const fs::path a = shard("a", "0/3", kA);
  const fs::path c = shard("c", "2/3", kB);
  std::string e = merge_error({a, c});
  EXPECT_NE(e.find("shard(s) 1/3 missing"), std::string::npos) << e;
  const fs::path a2 = shard("a2", "0/3", {});
  e = merge_error({a, a2, c});
  EXPECT_NE(e.find("shard 0/3 is given twice"), std::string::npos) << e;
  e = error_of([&] { sweep::merge_runs({{a, c}, a / "merged", false}); });
  EXPECT_NE(e.find("merge never writes into a shard"), std::string::npos) << e;
  EXPECT_FALSE(fs::exists(a / "merged"));
}

}  // namespace
}  // namespace tb
