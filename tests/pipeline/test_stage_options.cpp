// The `stages:` map: every key reaches its field, bad keys and values are errors naming the file
// and the key, and the canonical text follows every value.
#include <gtest/gtest.h>

#include <fstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/model/stage_options.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::model {
namespace {

namespace fs = std::filesystem;

using tb::testing::error_of;

ReconstructOptions from_text(const std::string& yaml, const fs::path& file) {
  std::ofstream(file) << yaml;
  return load_stages_file(file);
}

TEST(StageOptions, NestedKeysReachTheirFields) {
  tb::testing::TempDir dir;
  const ReconstructOptions o = from_text(
      "stages:\n"
      "  pairing: {max_gap_ms: 40}\n"
      "  pose: {lateral_level: 0.6, left_view_side: right, criterion: closest_class,\n"
      "         adapt_sigma: false, foreground: {central_component: false}}\n"
      "  segmentation: {search_below_top_mm: 0, lateral_arm_side: nearer, gradient_size: 15,\n"
      "                 foreground: {histogram_bins: 128}}\n"
      "  outliers_segment: {k: 30, mode: pcl}\n"
      "  coarse: {pre_rotation_deg: 20, method: M4, sides: geometry}\n"
      "name: other readers' keys are left alone\n",
      dir / "s.yaml");
  EXPECT_EQ(o.pairing.max_gap_ms, 40.0);
  EXPECT_EQ(o.pose.lateral_level, 0.6);
  EXPECT_EQ(o.pose.left_view_side, pose::LeftViewSide::Right);
  EXPECT_EQ(o.pose.criterion, pose::PoseCriterion::ClosestClass);
  EXPECT_FALSE(o.pose.adapt_sigma);
  EXPECT_FALSE(o.pose.foreground.central_component);
  EXPECT_TRUE(o.segmentation.foreground.central_component);  // the other stage's own
  EXPECT_EQ(o.segmentation.foreground.histogram_bins, 128);
  EXPECT_EQ(o.segmentation.bottom.search_below_top_mm, 0.0);
  EXPECT_EQ(o.segmentation.bottom.gradient_size, 15);
  EXPECT_EQ(o.segmentation.lateral_arm_side, seg::SegmentationParams::ArmSide::Nearer);
  EXPECT_EQ(o.outliers_segment.k, 30);
  EXPECT_EQ(o.outliers_segment.mode, cloud::OutlierParams::Mode::Pcl);
  EXPECT_EQ(o.outliers_whole.k, 100);  // untouched
  EXPECT_EQ(o.coarse.pre_rotation_deg, 20.0);
  EXPECT_EQ(o.coarse.method, "M4");
  EXPECT_EQ(o.coarse.sides, reg::LateralSides::Geometry);
}

TEST(StageOptions, TheListedValuesReadBackToTheSameOptions) {
  // Every key, some of them changed, written as `torsobench stages --yaml` does.
  ReconstructOptions changed;
  changed.pose.frontal_level = 0.8;
  changed.segmentation.bottom.fold_band_fraction = 0.5;
  changed.grabcut.iterations = 3;
  changed.bilateral.range_sigma_mm = 12.5;
  tb::testing::TempDir dir;
  std::ofstream(dir / "all.yaml") << stages_yaml(changed);
  const ReconstructOptions back = load_stages_file(dir / "all.yaml");
  EXPECT_EQ(stages_text(back), stages_text(changed));
  EXPECT_NE(stages_text(back), stages_text(ReconstructOptions{}));
}

TEST(StageOptions, BadKeysAndValuesNameTheFileAndTheKey) {
  tb::testing::TempDir dir;
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"stages: {pose: {lateral_levle: 0.5}}", "stages.pose.lateral_levle: unknown key"},
      {"stages: {posing: {}}", "stages.posing: unknown key"},
      {"stages: {pose: {lateral_level: high}}", "stages.pose.lateral_level"},
      {"stages: {pose: {adapt_sigma: 1}}", "stages.pose.adapt_sigma: must be true or false"},
      {"stages: {pose: {frontal_rule: middle}}", "'middle' is not one of midpoint|level|symmetry"},
      {"stages: {pose: 3}", "stages.pose: must be a map"},
      {"stages: {pose: {lateral_level: 1.5}}", "lateral_level"},
      {"stages: {segmentation: {search_below_top_mm: -5}}", "search_below_top_mm"},
      {"stages: {segmentation: {gradient_size: 20}}", "gradient_size"},
  };
  for (const auto& [text, expected] : cases) {
    const std::string e = error_of([&] { from_text(text, dir / "bad.yaml"); });
    EXPECT_NE(e.find((dir / "bad.yaml").string()), std::string::npos) << text << " -> " << e;
    EXPECT_NE(e.find(expected), std::string::npos) << text << " -> " << e;
  }
}

TEST(StageOptions, NoStagesKeyGivesTheDefaults) {
  tb::testing::TempDir dir;
  EXPECT_EQ(stages_text(from_text("name: x\n", dir / "s.yaml")), stages_text(ReconstructOptions{}));
}

}  // namespace
}  // namespace tb::model
