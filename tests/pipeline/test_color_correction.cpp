// The previous framework's first two colour steps (pipeline/model/color_correction.hpp,
// docs/color.md) on a model made by hand: a frontal view on the plane z = 0 left of x = 0, dark
// inside 20 mm of the left nipple (an areola) and light outside; a left view beside it. The
// lateral points within 2 mm of a frontal point take its colour (step 1); the others, within
// 150 mm of the nipple, take the colour of the frontal points on their own sphere about it
// (step 2): dark inside the areola's radius, light outside, whatever they held.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdint>

#include "pipeline/model/color_correction.hpp"

namespace tb::model {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

constexpr Rgb kDark = {100, 60, 50}, kLight = {220, 180, 160}, kGreen = {0, 200, 0};

Rgb areola(const Eigen::Vector3f& p) { return p.norm() < 20.0f ? kDark : kLight; }

TEST(ColorFromFrontal, TheLateralPointsTakeTheClosestFrontalColourThenTheirSpheres) {
  Reconstruction r;
  auto& m = r.model;
  for (int y = -60; y <= 60; ++y)
    for (int x = -60; x <= 0; ++x) {
      m.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
      m.rgb.push_back(areola(m.points.back()));
    }
  r.model_view_points[0] = m.points.size();
  // The left view: a strip overlapping the frontal edge within 1 mm (step 1), the rest over
  // 2 mm from it (step 2), all green; and two points beyond the 150 mm sphere, left alone.
  std::size_t near = 0;
  for (int y = -60; y <= 60; y += 2)
    for (double x = 0.5; x <= 60.0; x += 1.75) {
      m.points.emplace_back(static_cast<float>(x), static_cast<float>(y), 0.0f);
      m.rgb.push_back(kGreen);
      near += x < 1.0;
    }
  m.points.emplace_back(160.0f, 0.0f, 0.0f);
  m.rgb.push_back(kGreen);
  m.points.emplace_back(0.0f, 0.0f, 170.0f);
  m.rgb.push_back(kGreen);
  r.model_view_points[1] = m.points.size() - r.model_view_points[0];
  const Nipples nipples = {Eigen::Vector3d::Zero(), Eigen::Vector3d(-500.0, 0.0, 0.0)};
  ColorCorrection out;
  color_from_frontal(r, nipples, FrontalColoring{}, out);
  EXPECT_EQ(out.from_frontal, near);
  EXPECT_EQ(out.from_frontal + out.interpolated, r.model_view_points[1] - 2);
  std::size_t checked = 0;
  for (std::size_t i = r.model_view_points[0]; i + 2 < m.points.size(); ++i) {
    const Eigen::Vector3f& p = m.points[i];
    if (p.x() < 1.0f) {
      // Its closest frontal point is the grid's on x = 0, at the same y.
      EXPECT_EQ(m.rgb[i], areola(Eigen::Vector3f(0.0f, p.y(), 0.0f))) << p.transpose();
    } else if (std::abs(p.norm() - 20.0f) > 1.5f) {  // a shell straddling the rim mixes both
      EXPECT_EQ(m.rgb[i], areola(p)) << p.transpose();
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000u);
  EXPECT_EQ(m.rgb[m.points.size() - 2], kGreen);
  EXPECT_EQ(m.rgb[m.points.size() - 1], kGreen);
  // The frontal view keeps its own colours.
  for (std::size_t i = 0; i < r.model_view_points[0]; ++i) ASSERT_EQ(m.rgb[i], areola(m.points[i]));
}

TEST(ColorFromFrontal, BadInputIsAnErrorThatSaysWhat) {
  Reconstruction r;
  r.model.points = {Eigen::Vector3f::Zero()};
  const Nipples nipples = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  ColorCorrection out;
  try {
    color_from_frontal(r, nipples, FrontalColoring{}, out);
    ADD_FAILURE() << "no colours accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("no colours"), std::string::npos) << e.what();
  }
  r.model.rgb = {kLight};
  FrontalColoring o;
  o.shell_mm = 0.0;
  try {
    color_from_frontal(r, nipples, o, out);
    ADD_FAILURE() << "a zero shell accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("shell_mm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tb::model
