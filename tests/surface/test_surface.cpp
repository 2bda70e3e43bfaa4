// The surface stage on shapes whose answer is known: a plane with a square hole (its area, the
// hole's area, one hole), a hemisphere seen from its pole (its area 2 pi r², normals outward,
// towards the camera), a point layer a few mm thick (smoothed into one sheet), and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "pipeline/surface/surface.hpp"

namespace tb::surface {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A 300 x 300 mm plane at z = 1000 mm, sampled every 1 mm, without the 60 x 60 mm square at
// its middle.
std::vector<Eigen::Vector3f> plane_with_hole() {
  std::vector<Eigen::Vector3f> p;
  for (int y = -150; y <= 150; ++y)
    for (int x = -150; x <= 150; ++x)
      if (std::abs(x) > 30 || std::abs(y) > 30)
        p.emplace_back(static_cast<float>(x), static_cast<float>(y), 1000.0f);
  return p;
}

TEST(Surface, APlaneWithASquareHoleHasItsAreaAndOneHoleOfTheSquaresArea) {
  SurfaceOptions o;
  o.smooth_neighbors = 0;  // exact points: nothing to smooth
  SurfaceStats st;
  const io::Mesh m = reconstruct_surface(plane_with_hole(), o, &st);
  // The voxel centroids lie 3 mm apart, inset 1 mm from the plane's and the hole's edges: the
  // meshed area is (298² - 62²) mm² give or take those insets (within 2 %).
  const double expected = 298.0 * 298.0 - 62.0 * 62.0;
  EXPECT_NEAR(st.area_mm2, expected, 0.02 * expected);
  EXPECT_EQ(st.holes, 1u);
  // The hole, bounded by the voxel centroids around it: 62 mm a side (within 5 %).
  EXPECT_NEAR(st.hole_area_mm2, 62.0 * 62.0, 0.05 * 62.0 * 62.0);
  EXPECT_NEAR(st.outer_boundary_mm, 4 * 298.0, 0.05 * 4 * 298.0);
  // Every normal faces the camera at the origin: -z.
  for (const auto& n : m.normals) ASSERT_LT(n.z(), -0.99f);
  EXPECT_EQ(m.normals.size(), m.vertices.size());
}

TEST(Surface, AHemisphereFacingTheCameraHasItsAreaAndOutwardNormals) {
  // r = 100 mm, centre at z = 1000 mm, the pole towards the camera (z = 900 mm), sampled on a
  // 1 mm grid in x, y; its outward normals point towards the camera.
  const double r = 100.0;
  std::vector<Eigen::Vector3f> p;
  for (int y = -100; y <= 100; ++y) {
    for (int x = -100; x <= 100; ++x) {
      const double d2 = double(x) * x + double(y) * y;
      if (d2 > 0.98 * r * r) continue;  // the rim's slope exceeds any sampling
      p.emplace_back(static_cast<float>(x), static_cast<float>(y),
                     static_cast<float>(1000.0 - std::sqrt(r * r - d2)));
    }
  }
  SurfaceOptions o;
  o.smooth_neighbors = 0;
  SurfaceStats st;
  const io::Mesh m = reconstruct_surface(p, o, &st);
  // The cap up to the radius sqrt(0.98) r: 2 pi r h with h = r (1 - sqrt(1 - 0.98)).
  const double cap = 2.0 * kPi * r * r * (1.0 - std::sqrt(0.02));
  EXPECT_NEAR(st.area_mm2, cap, 0.03 * cap);
  EXPECT_EQ(st.holes, 0u);
  const Eigen::Vector3f centre(0.0f, 0.0f, 1000.0f);
  for (std::size_t i = 0; i < m.vertices.size(); ++i) {
    const Eigen::Vector3f out = (m.vertices[i] - centre).normalized();
    ASSERT_GT(m.normals[i].dot(out), 0.9f) << i;  // outward
  }
  // The surface lies on the sphere: samples within 0.5 mm of it (chords of 3 mm on r = 100 mm
  // sag by 0.01 mm; the voxel centroids sit inside the sphere by about as much).
  for (const auto& s : sample_surface(m, 2.0)) ASSERT_NEAR((s - centre).norm(), r, 0.5);
}

TEST(Surface, SmoothingMakesAThickLayerOneSheet) {
  // The plane again, without its hole, its points scattered +-2 mm in depth (three registered
  // views' layer, which 3 mm voxels split into two sheets of centroids): unsmoothed, the
  // advancing front folds between them, with some hundred holes and 40 % more area; smoothed,
  // one sheet within 1.5 mm of the plane (under the layer's half-thickness), nearly whole, its
  // area within 6 % of the plane's (measured: 2 holes, +4 %, 1.2 mm).
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> dz(-2.0f, 2.0f);
  std::vector<Eigen::Vector3f> p;
  for (int y = -100; y <= 100; ++y)
    for (int x = -100; x <= 100; ++x)
      p.emplace_back(static_cast<float>(x), static_cast<float>(y), 1000.0f + dz(rng));
  SurfaceStats smooth, raw;
  SurfaceOptions o;
  const io::Mesh m = reconstruct_surface(p, o, &smooth);
  o.smooth_neighbors = 0;
  reconstruct_surface(p, o, &raw);
  EXPECT_LE(smooth.holes, 3u);
  EXPECT_GE(raw.holes, 50u);
  EXPECT_NEAR(smooth.area_mm2, 198.0 * 198.0, 0.06 * 198.0 * 198.0);
  double worst = 0.0;
  for (const auto& v : m.vertices) worst = std::max(worst, std::abs(double(v.z()) - 1000.0));
  EXPECT_LT(worst, 1.5);
  EXPECT_GT(raw.area_mm2, smooth.area_mm2);  // the folds of the unsmoothed layer
}

TEST(Surface, TooFewPointsAndBadOptionsAreErrorsThatNameThem) {
  EXPECT_THROW(reconstruct_surface({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, SurfaceOptions{}),
               std::invalid_argument);
  SurfaceOptions o;
  o.voxel_mm = 0.0;
  try {
    o.validate();
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("voxel_mm"), std::string::npos);
  }
}

}  // namespace
}  // namespace tb::surface
