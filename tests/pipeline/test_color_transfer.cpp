// The colour transfer of eq. 3.1 (pipeline/cloud/color_transfer.hpp): a constant shift in lαβ,
// and a camera's exposure (a gain in RGB, which is a constant shift of l), are undone exactly
// (to the 8-bit rounding); a contrast change in one channel is undone by the standard deviations'
// ratio; no colours is an error.
#include <gtest/gtest.h>

#include <cstdlib>

#include "pipeline/cloud/color_transfer.hpp"

namespace tb::cloud {
namespace {

// Skin-like colours spread over a few tens of grey levels.
std::vector<Rgb8> skin() {
  std::vector<Rgb8> out;
  for (int i = 0; i < 400; ++i) {
    const int d = (i * 37) % 41 - 20, e = (i * 11) % 17 - 8;
    out.push_back({static_cast<std::uint8_t>(200 + d), static_cast<std::uint8_t>(150 + d + e),
                   static_cast<std::uint8_t>(125 + d - e)});
  }
  return out;
}

int max_difference(const std::vector<Rgb8>& a, const std::vector<Rgb8>& b) {
  int worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(int(a[i][k]) - int(b[i][k])));
  return worst;
}

TEST(ColorTransfer, AConstantShiftIsUndone) {
  const std::vector<Rgb8> truth = skin();
  std::vector<Rgb8> seen;
  const Eigen::Vector3d shift(-0.08, 0.02, -0.015);  // darker, a little green-blue
  for (const auto& c : truth) seen.push_back(from_lab_reinhard(to_lab_reinhard(c) + shift));
  EXPECT_GT(max_difference(seen, truth), 10);
  const ColorStats source = color_stats(seen), target = color_stats(truth);
  EXPECT_NEAR((source.mean - target.mean - shift).norm(), 0.0, 2e-3);  // 8-bit rounding
  transfer_colors(seen, source, target);
  EXPECT_LE(max_difference(seen, truth), 2);  // two roundings to 8 bits
}

TEST(ColorTransfer, AnExposureGainIsUndone) {
  const std::vector<Rgb8> truth = skin();
  std::vector<Rgb8> seen;
  for (const auto& c : truth)
    seen.push_back({static_cast<std::uint8_t>(std::lround(0.7 * c[0])),
                    static_cast<std::uint8_t>(std::lround(0.7 * c[1])),
                    static_cast<std::uint8_t>(std::lround(0.7 * c[2]))});
  transfer_colors(seen, color_stats(seen), color_stats(truth));
  EXPECT_LE(max_difference(seen, truth), 3);  // the gain's rounding, amplified by 1/0.7
}

TEST(ColorTransfer, AContrastChangeIsUndoneByTheDeviations) {
  const std::vector<Rgb8> truth = skin();
  const ColorStats t = color_stats(truth);
  std::vector<Rgb8> seen;
  for (const auto& c : truth) {
    Eigen::Vector3d lab = to_lab_reinhard(c);
    lab[0] = t.mean[0] + 0.5 * (lab[0] - t.mean[0]);  // half the lightness contrast
    seen.push_back(from_lab_reinhard(lab));
  }
  const ColorStats s = color_stats(seen);
  EXPECT_NEAR(s.stddev[0] / t.stddev[0], 0.5, 0.02);
  transfer_colors(seen, s, t);
  EXPECT_LE(max_difference(seen, truth), 3);
}

TEST(ColorTransfer, NoColoursIsAnError) { EXPECT_THROW(color_stats({}), std::invalid_argument); }

}  // namespace
}  // namespace tb::cloud
