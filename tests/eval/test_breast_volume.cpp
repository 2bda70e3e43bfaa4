// Breast volume and nipple on analytic shapes (issue #21): a hemisphere on a plane, a cone on a
// tilted plane (its tip is the nipple), a dome whose nipple is not its highest point (also in a
// noisy cloud), a
// hemisphere on a cylinder (a curved chest, which the wall follows), a hole in the breast, and
// bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

#include "eval/breast_volume.hpp"

namespace tb::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Surface {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> faces;
};

// z = f(x, y) on a 1 mm grid over [-half, half]², triangulated; `keep` drops vertices (holes).
Surface height_field(const std::function<double(double, double)>& f, int half = 110,
                     const std::function<bool(double, double)>& keep = nullptr) {
  Surface s;
  const int n = 2 * half + 1;
  std::vector<int> index(static_cast<std::size_t>(n) * n, -1);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) {
      const double x = i - half, y = j - half;
      if (keep && !keep(x, y)) continue;
      index[static_cast<std::size_t>(j) * n + i] = static_cast<int>(s.vertices.size());
      s.vertices.emplace_back(static_cast<float>(x), static_cast<float>(y),
                              static_cast<float>(f(x, y)));
    }
  }
  for (int j = 0; j + 1 < n; ++j) {
    for (int i = 0; i + 1 < n; ++i) {
      const int a = index[static_cast<std::size_t>(j) * n + i];
      const int b = index[static_cast<std::size_t>(j) * n + i + 1];
      const int c = index[static_cast<std::size_t>(j + 1) * n + i];
      const int d = index[static_cast<std::size_t>(j + 1) * n + i + 1];
      if (a >= 0 && b >= 0 && d >= 0) s.faces.emplace_back(a, b, d);
      if (a >= 0 && d >= 0 && c >= 0) s.faces.emplace_back(a, d, c);
    }
  }
  return s;
}

// A circle of radius r about (0, 0) on the surface z = f.
std::vector<Eigen::Vector3d> circle(double r, const std::function<double(double, double)>& f) {
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < 72; ++k) {
    const double t = 2.0 * kPi * k / 72.0, x = r * std::cos(t), y = r * std::sin(t);
    out.emplace_back(x, y, f(x, y));
  }
  return out;
}

double bump(double x, double y, double R) {
  const double r2 = x * x + y * y;
  return r2 < R * R ? std::sqrt(R * R - r2) : 0.0;
}

TEST(BreastVolume, AHemisphereOnAPlaneIsTwoThirdsPiRCubed) {
  const double R = 50.0;
  const auto f = [&](double x, double y) { return bump(x, y, R); };
  const Surface s = height_field(f);
  const BreastVolume b =
      breast_volume(s.vertices, s.faces, circle(60.0, [](double, double) { return 0.0; }));
  // The 1 mm grid's rim (where the sphere turns vertical) costs well under 1 %.
  EXPECT_NEAR(b.volume_mm3, 2.0 / 3.0 * kPi * R * R * R, 0.01 * 2.0 / 3.0 * kPi * R * R * R);
  EXPECT_NEAR((b.apex - Eigen::Vector3d(0, 0, R)).norm(), 0.0, 1.0);
  EXPECT_NEAR(b.apex_height_mm, R, 0.1);
  EXPECT_NEAR(b.covered_pct, 100.0, 1e-9);
  // A flat chest has no curvature to fit: the axis stands 1 m behind, where the plane is a
  // cylinder to within hundredths of a millimetre over the ring.
  EXPECT_NEAR(b.axis_radius_mm, 1000.0, 1e-9);
  EXPECT_LT(b.wall_rms_mm, 0.01);
  EXPECT_GT(b.normal.z(), 0.99);  // turned towards the breast
}

TEST(BreastVolume, TheNippleOfAConeOnATiltedChestIsItsTip) {
  // A cone of height 40 mm and base radius 50 mm standing (in z) on the plane z = 0.3 x + 0.1 y:
  // the volume between them is pi r² h / 3 whichever way it is integrated.
  const auto plane = [](double x, double y) { return 0.3 * x + 0.1 * y; };
  const auto f = [&](double x, double y) {
    const double r = std::hypot(x, y);
    return plane(x, y) + (r < 50.0 ? 40.0 * (1.0 - r / 50.0) : 0.0);
  };
  const Surface s = height_field(f);
  const BreastVolume b = breast_volume(s.vertices, s.faces, circle(58.0, plane));
  EXPECT_NEAR(b.volume_mm3, kPi * 50.0 * 50.0 * 40.0 / 3.0, 0.01 * kPi * 50.0 * 50.0 * 40.0 / 3.0);
  EXPECT_LT((b.apex - Eigen::Vector3d(0.0, 0.0, 40.0)).norm(), 1.0);
  // Its tip is also its sharpest peak: the nipple, within the 1 mm grid's vertex.
  EXPECT_LT((b.nipple - Eigen::Vector3d(0.0, 0.0, 40.0)).norm(), 1.5);
}

// A sagging breast: a broad dome (radius 60 mm, 30 mm high) whose highest point is its centre,
// with a 3 mm Gaussian nipple (sigma 4 mm) 30 mm below it, 4.5 mm lower than the top.
double sagging_breast(double x, double y) {
  const double r2 = (x * x + y * y) / (60.0 * 60.0);
  const double dome = r2 < 1.0 ? 30.0 * (1.0 - r2) : 0.0;
  return dome + 3.0 * std::exp(-(x * x + (y + 30.0) * (y + 30.0)) / (2.0 * 16.0));
}

TEST(BreastVolume, TheNippleIsTheSharpPeakNotTheHighestPoint) {
  // The apex is the dome's top; the nipple is the bump, which curves both ways far more tightly
  // than the dome.
  const auto f = sagging_breast;
  const Surface s = height_field(f);
  const BreastVolume b =
      breast_volume(s.vertices, s.faces, circle(70.0, [](double, double) { return 0.0; }));
  EXPECT_LT((b.nipple - Eigen::Vector3d(0.0, -30.0, f(0.0, -30.0))).norm(), 1.5);
  EXPECT_LT((b.apex - Eigen::Vector3d(0.0, 0.0, 30.0)).norm(), 1.5);  // the highest point
}

TEST(BreastVolume, OnASmallBaseTheNippleIsSoughtOverItsInnerHalf) {
  // A small sagging breast (a dome of radius 30 mm, 12 mm high, its 2 mm nipple 12 mm below the
  // top) on a base of radius 35 mm: the 25 mm inset would leave only the top's 10 mm; the base's
  // inner half (17.5 mm) still holds the nipple.
  const auto f = [](double x, double y) {
    const double r2 = (x * x + y * y) / (30.0 * 30.0);
    const double dome = r2 < 1.0 ? 12.0 * (1.0 - r2) : 0.0;
    return dome + 2.0 * std::exp(-(x * x + (y + 12.0) * (y + 12.0)) / (2.0 * 9.0));
  };
  const Surface s = height_field(f);
  const BreastVolume b =
      breast_volume(s.vertices, s.faces, circle(35.0, [](double, double) { return 0.0; }));
  EXPECT_LT((b.nipple - Eigen::Vector3d(0.0, -12.0, f(0.0, -12.0))).norm(), 1.5);
}

TEST(BreastVolume, InANoisyCloudTheNippleIsWhereTheCandidatesAgree) {
  // The dome and nipple above, measured on its mesh, the nipple sought among a scattered cloud:
  // the vertices with seeded noise (sigma 1.4 mm along z, a depth sensor's at a metre). One
  // noisy point's quadric can curve more sharply than the nipple's; averaged over its 16 nearest
  // candidates (`nipple_consensus`) it does not, and their mean position smooths the noise.
  // Judged alone (nipple_consensus = 1), five of these eight clouds put it 3.0-46 mm off.
  const auto f = sagging_breast;
  const Surface s = height_field(f);
  const Eigen::Vector3d nipple(0.0, -30.0, f(0.0, -30.0));
  for (unsigned seed = 1; seed <= 8; ++seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<float> noise(0.0f, 1.4f);
    std::vector<Eigen::Vector3f> cloud = s.vertices;
    for (auto& p : cloud) p.z() += noise(rng);
    BreastVolumeOptions o;
    o.peak_points = &cloud;
    const BreastVolume b =
        breast_volume(s.vertices, s.faces, circle(70.0, [](double, double) { return 0.0; }), o);
    EXPECT_LT((b.nipple - nipple).norm(), 3.0) << "seed " << seed;
  }
}

TEST(BreastVolume, OnACurvedChestTheWallFollowsIt) {
  // The chest a cylinder of radius 150 mm (its axis along y), a hemisphere of 40 mm on it (added
  // in z, so not radially: 2/3 pi R³ is the volume between the two in z, and radially it is
  // within 2 %). The axis fitted through the base is the cylinder's own, and the wall its
  // radius, so the ring fits to the grid's resolution.
  const double R = 40.0;
  const auto chest = [](double x, double) { return std::sqrt(150.0 * 150.0 - x * x); };
  const auto f = [&](double x, double y) { return chest(x, y) + bump(x, y, R); };
  const Surface s = height_field(f);
  const BreastVolume b = breast_volume(s.vertices, s.faces, circle(50.0, chest));
  EXPECT_NEAR(b.volume_mm3, 2.0 / 3.0 * kPi * R * R * R, 0.02 * 2.0 / 3.0 * kPi * R * R * R);
  EXPECT_NEAR(b.axis_radius_mm, 150.0, 1.0);
  EXPECT_LT(b.wall_rms_mm, 0.05);
}

TEST(BreastVolume, AHoleIsLeftOutAndCounted) {
  const auto f = [&](double x, double y) { return bump(x, y, 50.0); };
  // A 20 mm square hole on the breast's side.
  const Surface s = height_field(
      f, 110, [](double x, double y) { return !(x > 15.0 && x < 35.0 && y > -10.0 && y < 10.0); });
  const BreastVolume b =
      breast_volume(s.vertices, s.faces, circle(60.0, [](double, double) { return 0.0; }));
  const double base = kPi * 60.0 * 60.0;
  EXPECT_NEAR(b.covered_pct, 100.0 * (1.0 - 21.0 * 21.0 / base), 0.5);  // the hole's cells
  EXPECT_LT(b.volume_mm3, 2.0 / 3.0 * kPi * 50.0 * 50.0 * 50.0);
}

TEST(BreastVolume, BadInputIsAnErrorThatSaysWhat) {
  const Surface s = height_field([](double, double) { return 0.0; }, 20);
  EXPECT_THROW(breast_volume(s.vertices, s.faces, {{0, 0, 0}, {1, 0, 0}}), std::invalid_argument);
  EXPECT_THROW(breast_volume(s.vertices, {}, circle(10.0, [](double, double) { return 0.0; })),
               std::invalid_argument);
  // A base larger than the surface: no ring to fit the wall to.
  try {
    breast_volume(s.vertices, s.faces, circle(60.0, [](double, double) { return 0.0; }));
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ring"), std::string::npos) << e.what();
  }
  BreastVolumeOptions o;
  o.nipple_inset_mm = -1.0;
  try {
    breast_volume(s.vertices, s.faces, circle(10.0, [](double, double) { return 0.0; }), o);
    ADD_FAILURE() << "a negative inset accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("nipple_inset_mm"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace tb::eval
