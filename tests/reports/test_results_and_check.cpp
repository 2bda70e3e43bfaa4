// results.csv (schema, torn tails), the CSV reader, the thesis reference tables and the CI gate.
#include <gtest/gtest.h>

#include <array>
#include <fstream>
#include <map>

#include "reports/check.hpp"
#include "reports/csv.hpp"
#include "reports/report.hpp"
#include "reports/results.hpp"
#include "reports/thesis_reference.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::reports {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& f, const std::string& s) {
  std::ofstream o(f, std::ios::binary);
  o << s;
}

ResultRow cell(const std::string& patient, const std::string& method, double mean_mm,
               bool frontal_hit = true) {
  ResultRow r;
  r.set("patient", patient);
  r.set("scenario", std::string("S2"));
  r.set("method", method);
  r.set("status", std::string("ok"));
  r.set("config_hash", std::string("abc"));
  r.set("mean_ref_to_model_mm", mean_mm);
  r.set("jaccard_rPC_F", 0.80);
  r.set_flag("pose_hit_frontal", frontal_hit);
  r.set("rotation_error_left_deg", 1.0);
  r.set("time_cell_ms", 1234.0);
  return r;
}

TEST(Csv, ParsesQuotesCommasAndNewlinesInCells) {
  const CsvTable t = parse_csv("a,b\n\"x, \"\"y\"\"\",\"two\nlines\"\r\n3,\n", "mem");
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(t.rows[0][0], "x, \"y\"");
  EXPECT_EQ(t.rows[0][1], "two\nlines");
  EXPECT_EQ(t.rows[1][1], "");
  // The writer's escaping reads back to the same cells.
  EXPECT_EQ(parse_csv(to_csv(t), "mem").rows, t.rows);
}

TEST(Csv, ARowOfTheWrongWidthIsAnErrorNamingTheLine) {
  try {
    parse_csv("a,b\n1,2\n3\n", "results.csv");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("results.csv: line 3 has 1 cells, the header has 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(Results, FirstColumnsAndUnitsAreTheContract) {
  const auto& c = results_columns();
  ASSERT_GE(c.size(), 5u);
  EXPECT_EQ(std::vector<std::string>(c.begin(), c.begin() + 5),
            (std::vector<std::string>{"patient", "scenario", "method", "status", "message"}));
  for (const char* name : {"mean_ref_to_model_mm", "hausdorff_ref_to_model_mm",
                           "time_registration_ms", "jaccard_wPC_F", "rotation_error_left_deg",
                           "config_hash", "git_revision", "schema_version"}) {
    EXPECT_NE(std::find(c.begin(), c.end(), name), c.end()) << name;
  }
  ResultRow r;
  EXPECT_THROW(r.set("no_such_column", std::string("1")), std::logic_error);
}

TEST(Results, ATornLastLineIsDroppedOnResumeAndMessagesStayOnOneLine) {
  tb::testing::TempDir dir;
  ResultRow a = cell("P1", "M3", 2.5);
  a.set("message", std::string("two\nlines"));
  const ResultRow b = cell("P2", "M3", 3.0);
  const std::string whole = results_header_line() + results_line(a) + results_line(b);
  EXPECT_EQ(std::count(whole.begin(), whole.end(), '\n'), 3);
  // Killed in the middle of writing b's line.
  write_text(dir / "results.csv", whole.substr(0, whole.size() - 20));
  EXPECT_THROW(read_results(dir / "results.csv"), std::runtime_error);
  const auto rows = read_results(dir / "results.csv", true);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].key(), "P1/S2/M3");
  EXPECT_EQ(rows[0].text("message"), "two lines");
  EXPECT_DOUBLE_EQ(*rows[0].number("mean_ref_to_model_mm"), 2.5);
}

TEST(Results, AFileOfAnotherSchemaIsRefusedByName) {
  tb::testing::TempDir dir;
  write_text(dir / "results.csv", "patient,scenario\nP1,S1\n");
  try {
    read_results(dir / "results.csv");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("results.csv: not a results.csv of schema version"),
              std::string::npos);
  }
}

TEST(Results, AVersion1FileReadsWithTheAppendedColumnsEmpty) {
  // Schema 2 only appended columns: a version-1 file (its first 88 columns) still reads.
  tb::testing::TempDir dir;
  const auto& c = results_columns();
  ASSERT_GT(c.size(), kResultsSchemaV1Columns);
  EXPECT_EQ(c[kResultsSchemaV1Columns - 1], "time_cell_ms");
  EXPECT_EQ(c[kResultsSchemaV1Columns], "pose_sigma_frames");
  // Schema 3 appended after version 2's last column.
  EXPECT_EQ(c[kResultsSchemaV2Columns - 1], "notes");
  EXPECT_EQ(c[kResultsSchemaV2Columns], "mean_model_to_ref_footprint_mm");
  // Schema 4 appended after version 3's last column.
  EXPECT_EQ(c[kResultsSchemaV3Columns - 1], "time_fine_right_ms");
  EXPECT_EQ(c[kResultsSchemaV3Columns], "reference_alignment");
  // Schema 5 appended after version 4's last column.
  EXPECT_EQ(c[kResultsSchemaV4Columns - 1], "reference_alignment_median_mm");
  EXPECT_EQ(c[kResultsSchemaV4Columns], "mesh_triangles");
  // Schema 6 appended after version 5's last column.
  EXPECT_EQ(c[kResultsSchemaV5Columns - 1], "time_mesh_ms");
  EXPECT_EQ(c[kResultsSchemaV5Columns], "breast_volume_left_ml");
  // Schema 7 appended after version 6's last column.
  EXPECT_EQ(c[kResultsSchemaV6Columns - 1], "time_color_ms");
  EXPECT_EQ(c[kResultsSchemaV6Columns], "color_from_frontal_points");
  // Schema 8 appended after version 7's last column.
  EXPECT_EQ(c[kResultsSchemaV7Columns - 1], "color_interpolated_points");
  EXPECT_EQ(c[kResultsSchemaV7Columns], "overlap_left_pct");
  EXPECT_EQ(c.back(), "suspect_reasons");
  std::string header, row;
  for (std::size_t i = 0; i < kResultsSchemaV1Columns; ++i) {
    header += (i ? "," : "") + c[i];
    row += i == 0 ? "P1" : i == 1 ? "S1" : i == 2 ? "M3" : i == 3 ? "ok" : "";
    if (i + 1 < kResultsSchemaV1Columns) row += ",";
  }
  write_text(dir / "results.csv", header + "\n" + row + "\n");
  const auto rows = read_results(dir / "results.csv");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].text("patient"), "P1");
  EXPECT_EQ(rows[0].text("notes"), "");
  EXPECT_FALSE(rows[0].number("pose_sigma_frames"));
}

TEST(ThesisReference, ReadsTheTranscribedSummaryRows) {
  // Thesis table B.13 (S1, mean distance 3dMD -> Kinect): Average 2.66 for M1, 2.5 for M4.
  const ReferenceTable t = read_reference_table(default_reference_dir(), "B_13");
  EXPECT_DOUBLE_EQ(*t.number("Average", t.column("M1")), 2.66);
  EXPECT_DOUBLE_EQ(*t.number("Average", t.column("M4")), 2.5);
  EXPECT_DOUBLE_EQ(*t.number("Median", t.column("M2")), 4.471);
  const auto [m, s] = parse_plus_minus("13.4 \u00b1 10.4");
  EXPECT_DOUBLE_EQ(*m, 13.4);
  EXPECT_DOUBLE_EQ(*s, 10.4);
  EXPECT_FALSE(parse_plus_minus("–").first);
}

// The gate: a baseline written from one run, then a run with changes.
struct Gate : ::testing::Test {
  tb::testing::TempDir dir;
  fs::path base_run = dir / "base", run = dir / "run", baseline = dir / "baseline.yaml";
  void SetUp() override {
    fs::create_directories(base_run);
    fs::create_directories(run);
    write_results(base_run / "results.csv",
                  {cell("P1", "M3", 2.50), cell("P2", "M3", 3.00), cell("P1", "M4", 2.60)});
    ASSERT_EQ(update_baseline(base_run, baseline), 3);
  }
};

TEST_F(Gate, TheSameResultsPass) {
  const CheckOutcome c = check_run(base_run, baseline);
  EXPECT_TRUE(c.passed()) << c.table;
  EXPECT_EQ(c.cells_compared, 3);
  EXPECT_GT(c.metrics_compared, 6);
}

TEST_F(Gate, AChangeWithinToleranceAndTimingsPass) {
  ResultRow a = cell("P1", "M3", 2.65);  // +0.15 mm of the 0.2 mm allowed
  a.set("time_cell_ms", 99999.0);
  write_results(run / "results.csv", {a, cell("P2", "M3", 3.0), cell("P1", "M4", 2.6)});
  EXPECT_TRUE(check_run(run, baseline).passed());
}

TEST_F(Gate, AWorseMetricFailsNamingCellMetricAndAmounts) {
  write_results(run / "results.csv",
                {cell("P1", "M3", 2.95), cell("P2", "M3", 3.0), cell("P1", "M4", 2.6)});
  const CheckOutcome c = check_run(run, baseline);
  EXPECT_FALSE(c.passed());
  ASSERT_EQ(c.regressions, 1);
  const CheckFinding& f = c.findings.front();
  EXPECT_EQ(f.cell, "P1/S2/M3");
  EXPECT_EQ(f.metric, "mean_ref_to_model_mm");
  EXPECT_NEAR(f.change, 0.45, 1e-9);
  EXPECT_DOUBLE_EQ(f.tolerance, 0.2);
  EXPECT_NE(c.table.find("REGRESSION  P1/S2/M3  mean_ref_to_model_mm  2.5"), std::string::npos)
      << c.table;
  EXPECT_NE(c.table.find("+0.45"), std::string::npos) << c.table;
}

TEST_F(Gate, ANewlyFailingCellAMissingCellAndAMissedPoseFail) {
  ResultRow failed = cell("P2", "M3", 3.0);
  failed.set("status", std::string("failed"));
  failed.set("message", std::string("depth/0001_66.png: truncated PNG"));
  write_results(run / "results.csv", {cell("P1", "M3", 2.5, /*frontal_hit=*/false), failed});
  const CheckOutcome c = check_run(run, baseline);
  EXPECT_EQ(c.regressions, 3) << c.table;
  std::set<std::string> what;
  for (const auto& f : c.findings)
    if (f.regression) what.insert(f.cell + " " + f.metric);
  EXPECT_EQ(what, (std::set<std::string>{"P1/S2/M3 pose_hit_frontal", "P2/S2/M3 status",
                                         "P1/S2/M4 cell"}));
}

TEST_F(Gate, ABetterRunPassesAndReportsTheImprovement) {
  write_results(run / "results.csv",
                {cell("P1", "M3", 1.9), cell("P2", "M3", 3.0), cell("P1", "M4", 2.6)});
  const CheckOutcome c = check_run(run, baseline);
  EXPECT_TRUE(c.passed());
  EXPECT_EQ(c.improvements, 1);
}

TEST_F(Gate, ABadBaselineIsAnErrorNamingTheFileAndKey) {
  write_text(baseline,
             "format: torsobench-baseline/1\ntolerances:\n  mean_mm: {worse: higher, "
             "tolerance: 1}\ncells: {}\n");
  try {
    check_run(base_run, baseline);
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("baseline.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tolerances.mean_mm: not a results.csv column"),
              std::string::npos)
        << e.what();
  }
}

TEST(Report, SaysWhyDistancesAreMissingAndWhichReferencesWereAligned) {
  // P1's reference had no transform (aligned by ICP), P2 has no reference scan at all.
  tb::testing::TempDir run;
  ResultRow p1 = ResultRow(), p2 = ResultRow();
  for (ResultRow* r : {&p1, &p2}) {
    r->set("scenario", "S1");
    r->set("method", "M3");
    r->set("status", "ok");
  }
  p1.set("patient", "P1");
  p2.set("patient", "P2");
  p1.set("mean_ref_to_model_mm", 2.5);
  p1.set("reference_alignment", "icp");
  p1.set("reference_alignment_median_mm", 1.875);
  write_results(run / "results.csv", {p1, p2});
  write_report(ReportOptions{run.path(), run.path(), {}, "main"});
  std::ifstream in(run / "report.md");
  const std::string md((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("No reference scan (`ground_truth/reference.ply`), so no distances, for: P2."),
            std::string::npos);
  EXPECT_NE(md.find("The references of P1 had no `ground_truth/T_frontal_reference.txt`"),
            std::string::npos);
  EXPECT_NE(md.find("1.88–1.88 mm"), std::string::npos);
  // With no reference anywhere, the tables' emptiness is said as such.
  write_results(run / "results.csv", {p2});
  write_report(ReportOptions{run.path(), run.path(), {}, "main"});
  std::ifstream again(run / "report.md");
  const std::string md2((std::istreambuf_iterator<char>(again)), std::istreambuf_iterator<char>());
  EXPECT_NE(md2.find("No distances: no patient's dataset has `ground_truth/reference.ply`"),
            std::string::npos);
}

// Two patients x S1, S2 x M3 with known volumes: the report's Bland-Altman rows are the
// differences' mean, SD and limits, a mastectomy is left out, and the repeatability rows pool
// each breast's spread over the cells named.
TEST(Report, BreastVolumeAgreementAndRepeatability) {
  tb::testing::TempDir run;
  std::vector<ResultRow> rows;
  // Per patient and scenario, left and right: (model, error) in mL; P2's right is a mastectomy.
  const std::map<std::string, std::array<std::array<double, 2>, 2>> cells = {
      {"P1/S1", {{{410, 10}, {390, -10}}}},
      {"P1/S2", {{{420, 20}, {400, 0}}}},
      {"P2/S1", {{{310, 30}, {60, 50}}}},
      {"P2/S2", {{{300, 20}, {62, 52}}}}};
  for (const auto& [key, sides] : cells) {
    ResultRow r;
    r.set("patient", key.substr(0, 2));
    r.set("scenario", key.substr(3));
    r.set("method", "M3");
    r.set("status", "ok");
    for (std::size_t s = 0; s < 2; ++s) {
      const std::string side = s == 0 ? "left" : "right";
      r.set("breast_volume_" + side + "_ml", sides[s][0]);
      r.set("breast_volume_error_" + side + "_ml", sides[s][1]);
      r.set("treatment_" + side, std::string(key[1] == '2' && s == 1 ? "mastectomy" : "none"));
    }
    rows.push_back(r);
  }
  write_results(run / "results.csv", rows);
  write_report(ReportOptions{run.path(), run.path(), {}, "main"});
  const CsvTable ba = read_csv(run / "tables" / "bland_altman.csv");
  ASSERT_EQ(ba.rows.size(), 2u);
  // S1: differences 10, -10, 30: bias 10, SD 20, limits 10 -+ 39.2.
  EXPECT_EQ(ba.rows[0],
            (std::vector<std::string>{"S1", "M3", "3", "10.0", "20.0", "-29.2", "49.2"}));
  // S2: differences 20, 0, 20: bias 13.3, SD 11.5.
  EXPECT_EQ(ba.rows[1][3], "13.3");
  EXPECT_EQ(ba.rows[1][4], "11.5");
  const CsvTable rep = read_csv(run / "tables" / "volume_repeatability.csv");
  ASSERT_FALSE(rep.rows.empty());
  // Each breast's two values: {410, 420}, {390, 400}, {310, 300}: each 50 about its mean, pooled
  // over 3 degrees of freedom, SEM sqrt(50) = 7.1; SDC 1.96 sqrt(2) SEM = 19.6.
  EXPECT_EQ(rep.rows[0], (std::vector<std::string>{"every scenario and method", "3", "6", "7.1",
                                                   "1.9", "19.6"}));
}

}  // namespace

}  // namespace tb::reports
