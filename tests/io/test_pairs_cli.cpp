// export-pairs and bench-pairs through the CLI, on one short synthetic patient: the exported pairs
// hold what the fine stage sees, bench-pairs registers them with known errors, and bad options
// are one clear error.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "reports/csv.hpp"
#include "tests/support/run_cli.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb {
namespace {

namespace fs = std::filesystem;
using tb::testing::run_cli;

TEST(PairsCommands, ExportedPairsAreRegisteredWithTheirErrorsAndBound) {
  tb::testing::TempDir tmp{"torsobench_pairs"};
  const std::string ds = (tmp / "ds").string(), pairs = (tmp / "pairs").string();
  std::string out;
  int status = run_cli("synth --preset ci --patients 1 --frames 150 --out " + ds, out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;

  status = run_cli("export-pairs --dataset " + ds + " --scenario S1 --out " + pairs, out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(pairs)) dirs.push_back(e.path());
  ASSERT_EQ(dirs.size(), 2u) << out;  // the left and the right view of S1
  for (const auto& d : dirs) {
    for (const char* f : {"source.ply", "target.ply", "T_init.txt", "T_true.txt", "pair.yaml"})
      EXPECT_TRUE(fs::exists(d / f)) << d / f;
    // The source keeps its pixels (the projective association needs them).
    const io::Mesh m = io::read_ply(d / "source.ply");
    ASSERT_EQ(m.scalars.size(), 1u);
    EXPECT_EQ(m.scalars[0].name, "pixel");
    EXPECT_EQ(m.scalars[0].values.size(), m.vertices.size());
    io::read_transform_txt(d / "T_true.txt");  // rigid, or it throws
  }

  // A patient the dataset lists but that cannot be opened is reported and skipped; the others are
  // exported, and the command exits 1.
  {
    std::ofstream list(tmp / "ds" / "dataset.yaml", std::ios::app);
    list << "  - \"GHOST\"\n";
  }
  out.clear();
  status = run_cli(
      "export-pairs --dataset " + ds + " --scenario S1 --out " + (tmp / "pairs2").string(), out);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("GHOST: failed"), std::string::npos) << out;
  EXPECT_NE(out.find("wrote 2 pairs"), std::string::npos) << out;

  const std::string csv = (tmp / "bench.csv").string();
  status = run_cli("bench-pairs --pairs " + pairs +
                       " --method P2L_TUKEY --method SYM_PROJ --method M4 --repeats 2 "
                       "--param M4:max_iterations=2 --out " +
                       csv,
                   out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  const reports::CsvTable table = reports::read_csv(csv);  // every row as wide as the header
  ASSERT_EQ(table.rows.size(), 2u * 3 * 2) << out;         // pairs x methods x repeats
  const auto& h = table.header;
  auto col = [&](const std::string& name) {
    const auto it = std::find(h.begin(), h.end(), name);
    EXPECT_NE(it, h.end()) << name;
    return static_cast<std::size_t>(it - h.begin());
  };
  const std::size_t rot = col("rotation_error_deg"), trans = col("translation_error_mm"),
                    bound = col("knn_bound_ms"), status_col = col("status"),
                    iters = col("iterations"), method = col("method");
  for (const auto& r : table.rows) {
    EXPECT_EQ(r[status_col], "ok");
    EXPECT_GT(std::stod(r[bound]), 0.0);
    // METHOD:NAME goes to that method only: M4 stops after 2 iterations, the others do not.
    if (r[method] == "M4") {
      EXPECT_LE(std::stoi(r[iters]), 2);
      continue;
    }
    EXPECT_GT(std::stoi(r[iters]), 2) << r[method];
    // S1 (manual picks and masks): the margin the one-patient reconstruction test allows.
    EXPECT_LT(std::stod(r[rot]), 3.0) << r[method];
    EXPECT_LT(std::stod(r[trans]), 15.0) << r[method];
  }

  // One clear error each: a parameter no method takes, and a folder without pairs.
  out.clear();
  status = run_cli(
      "bench-pairs --pairs " + pairs + " --method P2L_TUKEY --param normal_kk=3 --out " + csv, out);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(out.find("--param normal_kk: none of the methods takes it"), std::string::npos) << out;
  out.clear();
  status = run_cli("bench-pairs --pairs " + ds + " --method P2L_TUKEY --out " + csv, out);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_NE(WEXITSTATUS(status), 0);
  EXPECT_NE(out.find("no pair folders"), std::string::npos) << out;
}

}  // namespace
}  // namespace tb
