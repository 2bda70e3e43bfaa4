// The methods' consensus (reports/consensus.hpp): a method far from what the others agree on is
// flagged, a group without a majority is flagged whole, and applying it twice changes nothing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "reports/consensus.hpp"

namespace tb::reports {
namespace {

// A turn about the vertical through the body, 1 m in front of the camera (where the probe is),
// then a shift along x.
Eigen::Matrix4d estimate(double yaw_deg, double tx_mm = 0.0) {
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d body(0.0, 0.0, 1000.0);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = R;
  T.topRightCorner<3, 1>() = body - R * body + Eigen::Vector3d(tx_mm, 0.0, 0.0);
  return T;
}

ResultRow row(const std::string& method, double left_yaw, double right_yaw = 30.0) {
  ResultRow r;
  r.set("patient", std::string("P1"));
  r.set("scenario", std::string("S2"));
  r.set("method", method);
  r.set("status", std::string("ok"));
  r.set("estimate_left", format_estimate(estimate(left_yaw)));
  r.set("estimate_right", format_estimate(estimate(right_yaw)));
  r.set_flag("suspect", false);
  r.set("suspect_reasons", std::string());
  return r;
}

TEST(Consensus, EstimatesRoundTripAndMalformedOnesAreIgnored) {
  const Eigen::Matrix4d T = estimate(-33.3, 12.5);
  const auto back = parse_estimate(format_estimate(T));
  ASSERT_TRUE(back);
  EXPECT_LT((*back - T).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_FALSE(parse_estimate("1 0 0"));
  EXPECT_FALSE(parse_estimate("1 0 0 0 1 2 3 4"));
  EXPECT_FALSE(parse_estimate("nan 0 0 0 1 2 3"));
  EXPECT_FALSE(parse_estimate(""));
}

TEST(Consensus, TheMethodFarFromTheOthersIsFlagged) {
  // Four methods within 1.3 deg of each other on the left view, one 7.8 deg from their medoid
  // (M2: the smallest summed distance to the others).
  std::vector<ResultRow> rows = {row("M1", -43.0), row("M2", -35.2), row("M3", -35.0),
                                 row("M4", -34.6), row("M5", -35.9)};
  apply_method_consensus(rows);
  EXPECT_EQ(rows[0].text("suspect"), "true");
  EXPECT_NE(rows[0].text("suspect_reasons").find("left: methods disagree (7.8 deg"),
            std::string::npos)
      << rows[0].text("suspect_reasons");
  for (std::size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].text("suspect"), "false") << rows[i].text("suspect_reasons");
    EXPECT_EQ(rows[i].text("methods_agree_left"), "4/5");
  }
  EXPECT_NEAR(*rows[0].number("method_deviation_left_deg"), 7.8, 0.01);
  EXPECT_EQ(*rows[1].number("method_deviation_left_deg"), 0.0);  // the medoid
  // Applied again (the report reads a finished run), nothing changes.
  std::vector<ResultRow> again = rows;
  apply_method_consensus(again);
  for (std::size_t i = 0; i < rows.size(); ++i) EXPECT_EQ(again[i].cells(), rows[i].cells());
}

TEST(Consensus, AMethodShiftedBeyondTheBoundIsFlaggedToo) {
  std::vector<ResultRow> rows = {row("M1", -35.0), row("M2", -35.1), row("M3", -35.0)};
  rows[0].set("estimate_left", format_estimate(estimate(-35.0, 20.0)));  // 20 mm off, same turn
  apply_method_consensus(rows);
  EXPECT_EQ(rows[0].text("suspect"), "true");
  EXPECT_NEAR(*rows[0].number("method_deviation_left_mm"), 20.0, 0.01);
  EXPECT_EQ(rows[1].text("suspect"), "false");
}

TEST(Consensus, NoMajorityFlagsTheWholeGroup) {
  std::vector<ResultRow> rows = {row("M1", -20.0), row("M2", -30.0), row("M3", -40.0),
                                 row("M4", -50.0)};
  apply_method_consensus(rows);
  for (const auto& r : rows) {
    EXPECT_EQ(r.text("suspect"), "true");
    EXPECT_NE(r.text("suspect_reasons").find("left: no consensus (1 of 4 methods agree)"),
              std::string::npos)
        << r.text("suspect_reasons");
  }
}

TEST(Consensus, KeepsTheRowsOwnReasonsAndNeedsThreeMethods) {
  std::vector<ResultRow> rows = {row("M1", -43.0), row("M2", -35.0), row("M3", -35.2)};
  rows[1].set_flag("suspect", true);
  rows[1].set("suspect_reasons", std::string("no infra-mammary fold found (BL by the fallback)"));
  apply_method_consensus(rows);
  EXPECT_EQ(rows[1].text("suspect"), "true");
  EXPECT_EQ(rows[1].text("suspect_reasons"), "no infra-mammary fold found (BL by the fallback)");
  EXPECT_EQ(rows[0].text("suspect"), "true");
  // Two methods are no majority of anything: nothing is set.
  std::vector<ResultRow> two = {row("M1", -43.0), row("M2", -35.0)};
  apply_method_consensus(two);
  EXPECT_EQ(two[0].text("suspect"), "false");
  EXPECT_TRUE(two[0].text("method_deviation_left_deg").empty());
}

}  // namespace
}  // namespace tb::reports
