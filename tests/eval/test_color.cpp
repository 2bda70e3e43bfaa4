// CIEDE2000 against Sharma, Wu and Dalal's published test pairs (Color Res. Appl. 30, 2005,
// table 1; 4 decimals given, so within 1e-4), and sRGB to CIELAB's known points.
#include <gtest/gtest.h>

#include "eval/color.hpp"

namespace tb::eval {
namespace {

TEST(Ciede2000, SharmasPublishedPairs) {
  struct Pair {
    Eigen::Vector3d a, b;
    double de;
  };
  const Pair pairs[] = {
      {{50.0, 2.6772, -79.7751}, {50.0, 0.0, -82.7485}, 2.0425},
      {{50.0, 3.1571, -77.2803}, {50.0, 0.0, -82.7485}, 2.8615},
      {{50.0, 2.8361, -74.0200}, {50.0, 0.0, -82.7485}, 3.4412},
      {{50.0, 0.0, 0.0}, {50.0, -1.0, 2.0}, 2.3669},
      {{50.0, 2.5, 0.0}, {73.0, 25.0, -18.0}, 27.1492},
      {{60.2574, -34.0099, 36.2677}, {60.4626, -34.1751, 39.4387}, 1.2644},
  };
  for (const auto& p : pairs) {
    EXPECT_NEAR(ciede2000(p.a, p.b), p.de, 1e-4) << p.a.transpose() << " / " << p.b.transpose();
    EXPECT_NEAR(ciede2000(p.b, p.a), p.de, 1e-4);  // symmetric
  }
  EXPECT_DOUBLE_EQ(ciede2000({40, 10, -5}, {40, 10, -5}), 0.0);
}

TEST(Ciede2000, SrgbToLabKnownPoints) {
  // White is L* 100 at the D65 white (a*, b* 0); black 0; mid grey 128 is L* 53.6.
  const Eigen::Vector3d white = srgb_to_lab({255, 255, 255});
  EXPECT_NEAR(white[0], 100.0, 1e-3);
  EXPECT_NEAR(white[1], 0.0, 1e-2);
  EXPECT_NEAR(white[2], 0.0, 1e-2);
  EXPECT_NEAR(srgb_to_lab({0, 0, 0})[0], 0.0, 1e-9);
  EXPECT_NEAR(srgb_to_lab({128, 128, 128})[0], 53.59, 0.01);
  // sRGB red: L* 53.24, a* 80.09, b* 67.20.
  const Eigen::Vector3d red = srgb_to_lab({255, 0, 0});
  EXPECT_NEAR(red[0], 53.24, 0.02);
  EXPECT_NEAR(red[1], 80.09, 0.05);
  EXPECT_NEAR(red[2], 67.20, 0.05);
}

}  // namespace
}  // namespace tb::eval
