// `torsobench compare` on constructed runs whose answers are known.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "pipeline/io/yaml_util.hpp"
#include "reports/compare.hpp"
#include "reports/csv.hpp"
#include "reports/results.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::reports {
namespace {

namespace fs = std::filesystem;

ResultRow cell(const std::string& patient, const std::string& method, double mean_mm,
               double jaccard, const std::string& status = "ok") {
  ResultRow r;
  r.set("patient", patient);
  r.set("scenario", std::string("S2"));
  r.set("method", method);
  r.set("status", status);
  r.set("mean_ref_to_model_mm", mean_mm);
  r.set("jaccard_rPC_F", jaccard);
  return r;
}

// Eight patients; M2 is M1 + 0.5 mm on every patient but P8 (where it is 0.3 mm better); M3 is
// M1 exactly; M4's cell of P1 failed.
fs::path write_run(const fs::path& dir) {
  std::vector<ResultRow> rows;
  for (int i = 1; i <= 8; ++i) {
    const std::string p = "P" + std::to_string(i);
    const double base = 2.0 + 0.25 * i;
    rows.push_back(cell(p, "M1", base, 0.8));
    rows.push_back(cell(p, "M2", i == 8 ? base - 0.3 : base + 0.5, 0.7));
    rows.push_back(cell(p, "M3", base, 0.8));
    rows.push_back(cell(p, "M4", base + 0.1 * i, 0.8, i == 1 ? "failed" : "ok"));
  }
  fs::create_directories(dir);
  write_results(dir / "results.csv", rows);
  return dir;
}

const CompareRow& find(const CompareOutcome& c, const std::string& method,
                       const std::string& metric) {
  for (const auto& r : c.rows) {
    if (r.method == method && r.metric == metric) return r;
  }
  throw std::runtime_error("no row " + method + " " + metric);
}

// The distance and a Jaccard column of the run in `dir`.
CompareOptions two_metrics(const fs::path& run, int resamples) {
  CompareOptions o;
  o.run = run;
  o.metrics = {"mean_ref_to_model_mm", "jaccard_rPC_F"};
  o.resamples = resamples;
  return o;
}

TEST(Compare, PairedDifferencesAgainstTheBaseline) {
  testing::TempDir tmp;
  const CompareOutcome c = compare_runs(two_metrics(write_run(tmp / "run"), 2000));
  // Baseline: the run's first method, M1; three methods x two metrics in the one scenario.
  ASSERT_EQ(c.rows.size(), 6u);
  const CompareRow& m2 = find(c, "M2", "mean_ref_to_model_mm");
  EXPECT_EQ(m2.baseline, "M1");
  EXPECT_EQ(m2.pairs, 8u);
  EXPECT_EQ(m2.wins, 1);  // lower is better: only P8
  EXPECT_EQ(m2.losses, 7);
  EXPECT_NEAR(*m2.diff_median, 0.5, 1e-12);
  EXPECT_NEAR(*m2.diff_mean, (7 * 0.5 - 0.3) / 8, 1e-12);
  // Exact signed-rank: the one negative difference has the smallest |d| (rank 1), so W+ = 35
  // and P(W+ >= 35) = P(W+ <= 1) = 2 / 256; two-sided 4 / 256.
  EXPECT_DOUBLE_EQ(m2.w_plus, 35.0);
  EXPECT_NEAR(m2.p_value, 4.0 / 256.0, 1e-12);
  // Significant alone, but not after Holm over the scenario's six comparisons (next test).
  EXPECT_EQ(m2.verdict, "no difference");
  // Jaccard is higher-is-better: M2's 0.1 lower on every patient is 8 losses.
  const CompareRow& j2 = find(c, "M2", "jaccard_rPC_F");
  EXPECT_FALSE(j2.lower_is_better);
  EXPECT_EQ(j2.losses, 8);
  EXPECT_EQ(j2.verdict, "worse");
  // Identical to the baseline: all ties, p = 1, interval [0, 0].
  const CompareRow& m3 = find(c, "M3", "mean_ref_to_model_mm");
  EXPECT_EQ(m3.ties, 8);
  EXPECT_EQ(m3.verdict, "tie");
  EXPECT_EQ(m3.p_value, 1.0);
  EXPECT_EQ(*m3.diff_mean_low, 0.0);
  EXPECT_EQ(*m3.diff_mean_high, 0.0);
  // A failed cell drops its patient from the pairs.
  EXPECT_EQ(find(c, "M4", "mean_ref_to_model_mm").pairs, 7u);
  // Friedman per metric over the 7 patients with every method.
  ASSERT_EQ(c.friedman.size(), 2u);
  EXPECT_EQ(c.friedman[0].blocks, 7u);
  EXPECT_TRUE(fs::exists(c.csv));
  EXPECT_TRUE(fs::exists(c.friedman_csv));
  ASSERT_EQ(c.figures.size(), 2u);
  EXPECT_TRUE(fs::exists(c.figures[0]));
  const CsvTable t = read_csv(c.csv);
  EXPECT_EQ(t.rows.size(), 6u);
  EXPECT_EQ(t.header[0], "scenario");
}

TEST(Compare, HolmAdjustsOverTheScenariosFamily) {
  testing::TempDir tmp;
  const CompareOutcome c = compare_runs(two_metrics(write_run(tmp / "run"), 500));
  // p of M2's distance is 4/256; the family's other p-values: M2 Jaccard 2/256 (8 of 8 losses),
  // M3's two ties 1, M4 distance 2/128 (7 of 7 worse), M4 Jaccard 1. Sorted, 4/256 sits in
  // place 2 or 3 of 6: Holm multiplies by 5 or 4, and the running maximum gives 5 * 4/256.
  EXPECT_NEAR(find(c, "M2", "mean_ref_to_model_mm").p_holm, 5 * 4.0 / 256.0, 1e-12);
  EXPECT_NEAR(find(c, "M2", "jaccard_rPC_F").p_holm, 6 * 2.0 / 256.0, 1e-12);
}

TEST(Compare, TwoIdenticalRunsAreAllTies) {
  testing::TempDir tmp;
  CompareOptions o = two_metrics(write_run(tmp / "a"), 500);
  o.against = write_run(tmp / "b");
  const CompareOutcome c = compare_runs(o);
  ASSERT_EQ(c.rows.size(), 8u);  // every method with itself
  for (const auto& r : c.rows) {
    EXPECT_EQ(r.verdict, "tie") << r.method << " " << r.metric;
    EXPECT_EQ(*r.diff_mean, 0.0);
    EXPECT_EQ(r.baseline, "b:" + r.method);
  }
  EXPECT_TRUE(c.friedman.empty());
}

TEST(Compare, BadOptionsNameWhatIsWrong) {
  testing::TempDir tmp;
  CompareOptions o;
  o.run = write_run(tmp / "run");
  const auto message = [&](CompareOptions x) {
    try {
      compare_runs(x);
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CompareOptions m = o;
  m.metrics = {"no_such_column"};
  EXPECT_NE(message(m).find("--metric no_such_column"), std::string::npos) << message(m);
  CompareOptions b = o;
  b.baseline = "M9";
  EXPECT_NE(message(b).find("M1, M2, M3, M4"), std::string::npos) << message(b);
  CompareOptions y = o;
  y.by = "patient";
  EXPECT_NE(message(y).find("--by patient"), std::string::npos);
  CompareOptions missing = o;
  missing.run = tmp / "nowhere";
  EXPECT_NE(message(missing).find("nowhere"), std::string::npos) << message(missing);
}

TEST(Compare, DirectionsAndTolerances) {
  EXPECT_TRUE(lower_is_better("mean_ref_to_model_mm"));
  EXPECT_TRUE(lower_is_better("time_registration_ms"));
  EXPECT_FALSE(lower_is_better("jaccard_wPC_F"));
  EXPECT_FALSE(lower_is_better("pose_hit_frontal"));
  EXPECT_DOUBLE_EQ(default_tie_tolerance("rotation_error_left_deg"), 0.01);
  EXPECT_DOUBLE_EQ(default_tie_tolerance("time_cell_ms"), 1.0);
  EXPECT_DOUBLE_EQ(default_tie_tolerance("dice_rPC_L"), 1e-3);
}

// The diagram's title states its p-value whole, the figure is as wide as its longest title line
// at 0.6 em a character, and a long method name on the left fits in front of the axis: Chromium
// clipped a 640-px figure's one-line title after "Friedman p = 0." and a 120-px margin's
// "P2L_PROJ_TUKEY (2.04)".
TEST(CdDiagram, TheTitleIsNotClipped) {
  FriedmanRow f;
  f.scenario = "S2";
  f.metric = "rotation_error_left_deg_with_a_long_metric_name";
  f.blocks = 24;
  f.methods = {"P2L_PROJ_TUKEY", "M2", "M3"};
  f.average_ranks = {1.5, 2.0, 2.5};
  f.p_value = 0.0282;
  f.critical_difference = 0.68;
  tb::testing::TempDir dir;
  write_cd_diagram(dir / "cd.svg", f);
  const std::string svg = io::read_text_file(dir / "cd.svg");
  EXPECT_NE(svg.find("Friedman p = 0.0282</text>"), std::string::npos) << svg;
  const std::string subtitle = "average ranks over 24 patients (1 = best); Friedman p = 0.0282";
  const auto at = svg.find("width=\"");
  ASSERT_NE(at, std::string::npos);
  const double width = std::stod(svg.substr(at + 7));
  EXPECT_GE(width, 40.0 + 0.6 * 12.0 * static_cast<double>(subtitle.size()));
  EXPECT_GE(width, 40.0 + 0.6 * 14.0 * static_cast<double>(("S2 · " + f.metric).size() - 1));
  const std::string label = "text-anchor=\"end\">P2L_PROJ_TUKEY (1.50)</text>";
  const auto end = svg.find(label);
  ASSERT_NE(end, std::string::npos) << svg;
  const auto x_at = svg.rfind("<text x=\"", end);
  const double x = std::stod(svg.substr(x_at + 9));
  EXPECT_GE(x, 0.6 * 13.0 * static_cast<double>(std::string("P2L_PROJ_TUKEY (1.50)").size()));
}

}  // namespace
}  // namespace tb::reports
