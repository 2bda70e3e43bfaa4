// `torsobench basins` end to end on pair folders written here: the same seed gives the same rows,
// a resumed study equals an uninterrupted one, and bad input fails before any work, naming it.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "reports/basins_report.hpp"
#include "reports/csv.hpp"
#include "scenarios/basins_study.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/temp_dir.hpp"
#include "tests/support/torso_cloud.hpp"

namespace tb {
namespace {

namespace fs = std::filesystem;
using tb::testing::error_of;

// Two pairs of the phantom torso (the known motion, and a second one), as export-pairs writes
// them.
void write_pairs(const fs::path& dir, bool with_truth = true) {
  const cloud::ViewCloud& target = tb::testing::phantom_torso_front();
  const Eigen::Vector3d c = target.centroid().cast<double>();
  const Eigen::Matrix4d motions[2] = {
      tb::testing::known_torso_motion(),
      tb::testing::motion_about(c, 6.0, Eigen::Vector3d(0, 1, 0), Eigen::Vector3d(4, 0, -5))};
  for (int k = 0; k < 2; ++k) {
    const fs::path d = dir / ("P" + std::to_string(k));
    fs::create_directories(d);
    reg::write_pair_cloud(d / "source.ply", tb::testing::moved_cloud(target, motions[k]));
    reg::write_pair_cloud(d / "target.ply", target);
    io::write_transform_txt(d / "T_init.txt", Eigen::Matrix4d::Identity());
    if (with_truth) io::write_transform_txt(d / "T_true.txt", motions[k].inverse());
    io::write_text_file(d / "pair.yaml", "patient: P\n");
  }
}

// basins.csv without its timing column.
std::vector<reports::CsvRow> untimed(const fs::path& csv) {
  reports::CsvTable t = reports::read_csv(csv);
  EXPECT_EQ(t.header.back(), "time_ms");
  for (auto& r : t.rows) r.pop_back();
  return t.rows;
}

struct BasinStudy : ::testing::Test {
  tb::testing::TempDir dir{"torsobench_basins"};
  sweep::BasinStudyOptions options(const std::string& out) const {
    sweep::BasinStudyOptions o;
    o.pairs = dir / "pairs";
    o.out = dir / out;
    o.methods = {"P2L", "P2P"};
    o.protocol.rotation_deg = {0, 5};
    o.protocol.draws = 2;
    o.jobs = 2;
    return o;
  }
  void SetUp() override { write_pairs(dir / "pairs"); }
};

TEST_F(BasinStudy, TheSameSeedGivesTheSameRowsAndAResumedStudyEqualsAnUninterruptedOne) {
  const sweep::BasinStudyOutcome a = sweep::run_basin_study(options("a"));
  EXPECT_EQ(a.trials, 2 * 2 * 2 * 2);
  EXPECT_EQ(a.computed, a.trials);
  const sweep::BasinStudyOutcome b = sweep::run_basin_study(options("b"));
  EXPECT_EQ(untimed(dir / "a" / "basins.csv"), untimed(dir / "b" / "basins.csv"));
  EXPECT_EQ(a.radii, b.radii);
  // Another seed, other starts.
  auto other = options("c");
  other.protocol.seed = 2;
  sweep::run_basin_study(other);
  EXPECT_NE(untimed(dir / "a" / "basins.csv"), untimed(dir / "c" / "basins.csv"));
  // Killed after five rows, the sixth torn: --resume computes the rest, and the file is the same.
  std::ifstream in(dir / "a" / "basins.csv");
  std::string text, l;
  for (int i = 0; i < 6 && std::getline(in, l); ++i) text += l + "\n";
  std::getline(in, l);
  text += l.substr(0, l.size() / 2);
  io::write_text_file(dir / "b" / "basins.csv", text);
  auto again = options("b");
  EXPECT_NE(error_of([&] { sweep::run_basin_study(again); }).find("--resume"), std::string::npos);
  again.resume = true;
  const sweep::BasinStudyOutcome r = sweep::run_basin_study(again);
  EXPECT_EQ(r.resumed, 5);
  EXPECT_EQ(r.computed, a.trials - 5);
  EXPECT_EQ(untimed(dir / "a" / "basins.csv"), untimed(dir / "b" / "basins.csv"));
  // Resuming with another protocol is refused.
  again.protocol.draws = 3;
  EXPECT_NE(error_of([&] { sweep::run_basin_study(again); }).find("another protocol"),
            std::string::npos);
  // The summary: one row per method and level, Wilson's interval around the rate.
  const reports::CsvTable s = reports::read_csv(dir / "a" / "basins_summary.csv");
  ASSERT_EQ(s.rows.size(), 4u);
  EXPECT_EQ(s.rows[0][0], "P2L");
  EXPECT_EQ(s.rows[0][4], "4");  // 2 pairs x 2 draws
  EXPECT_TRUE(fs::exists(dir / "a" / "basins_radius.csv"));
  EXPECT_TRUE(fs::exists(dir / "a" / "basins.md"));
  // compare --basins pairs the two methods run by run.
  const std::string table = reports::compare_basins(dir / "a", "P2L");
  EXPECT_NE(table.find("P2P"), std::string::npos) << table;
  const reports::CsvTable c = reports::read_csv(dir / "a" / "basins_compare.csv");
  ASSERT_EQ(c.rows.size(), 2u);  // P2P at the two levels
  EXPECT_EQ(c.rows[0][4], "4");  // 2 pairs x 2 draws, each from the same start
  EXPECT_NE(error_of([&] { reports::compare_basins(dir / "a", "M9"); }).find("--baseline M9"),
            std::string::npos);
}

TEST(BasinCompare, PairsRunsByStartAndCountsTheDiscordantOnes) {
  tb::testing::TempDir d{"torsobench_basin_compare"};
  // 12 starts at one level: A succeeds on all, B on the first 2: 10 discordant pairs for A.
  std::string csv =
      "pair,method,level,level_deg,level_mm,draw,start_rotation_deg,start_translation_mm,status,"
      "reason,iterations,rotation_error_deg,translation_error_mm,success,time_ms\n";
  for (int k = 0; k < 12; ++k) {
    csv += "P,A,0,20,5," + std::to_string(k) + ",20,5,ok,transform,5,1,1,true,1\n";
    csv += "P,B,0,20,5," + std::to_string(k) + ",20,5,ok,transform,5," + (k < 2 ? "1" : "15") +
           ",1," + (k < 2 ? "true" : "false") + ",1\n";
  }
  io::write_text_file(d / "basins.csv", csv);
  reports::compare_basins(d.path(), "A");
  const reports::CsvTable c = reports::read_csv(d / "basins_compare.csv");
  ASSERT_EQ(c.rows.size(), 1u);
  EXPECT_EQ(c.rows[0][0], "B");
  EXPECT_EQ(c.rows[0][7], "0");        // only B succeeded
  EXPECT_EQ(c.rows[0][8], "10");       // only A succeeded
  EXPECT_EQ(c.rows[0][9], "0.0020");   // 2 / 2^10
  EXPECT_EQ(c.rows[0][10], "14.000");  // median rotation difference B - A
  EXPECT_EQ(c.rows[0][15], "worse");
}

TEST_F(BasinStudy, AnUnknownMethodOrAPairWithoutTruthFailsBeforeAnyWork) {
  auto o = options("x");
  o.methods = {"P2L", "M9"};
  std::string e = error_of([&] { sweep::run_basin_study(o); });
  EXPECT_EQ(e.rfind("--method M9: ", 0), 0u) << e;
  EXPECT_FALSE(fs::exists(dir / "x" / "basins.csv"));
  o.methods = {"P2L"};
  o.protocol.rotation_deg = {};
  e = error_of([&] { sweep::run_basin_study(o); });
  EXPECT_EQ(e.rfind("--levels: ", 0), 0u) << e;
  o = options("y");
  o.pairs = dir / "untrue";
  write_pairs(o.pairs, false);
  e = error_of([&] { sweep::run_basin_study(o); });
  EXPECT_NE(e.find((o.pairs / "P0" / "T_true.txt").string() + ": missing"), std::string::npos) << e;
}

}  // namespace
}  // namespace tb
