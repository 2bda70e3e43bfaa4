// The phantom's exact breast measures (ground_truth/breasts.yaml, docs/clinical.md): the volume
// between the breast and the chest wall scales with the breast's projection (its displacement is
// linear in it, but for the 5 mm nipple); the nipple lies at the breast's front; the base is a
// closed loop around it, on the chest; a mastectomy leaves no volume.
#include <gtest/gtest.h>

#include <cmath>

#include "eval/breast_volume.hpp"
#include "ground_truth/phantom.hpp"

namespace tb::gt {
namespace {

TEST(BreastTruth, VolumeScalesWithProjectionAndTheNippleStandsInFront) {
  BodyParams p;
  const auto a = Phantom(p, BreathingParams{}).breast_truth(0.0, 0.0);
  p.breast_left.projection_mm *= 2.0;
  const auto b = Phantom(p, BreathingParams{}).breast_truth(0.0, 0.0);
  // Doubling the projection doubles the displacement but the nipple's; the surface's own
  // curvature adds a second-order term: within 10 %.
  const double ratio = b[0].volume_mm3 / a[0].volume_mm3;
  EXPECT_GT(ratio, 1.8);
  EXPECT_LT(ratio, 2.2);
  EXPECT_NEAR(b[1].volume_mm3, a[1].volume_mm3, 1e-6 * a[1].volume_mm3);  // the other unchanged
  for (int s = 0; s < 2; ++s) {
    EXPECT_GT(a[s].volume_mm3, 1e4) << s;  // a default breast: well over 10 mL
    EXPECT_GT(a[s].base.size(), 50u);
    // The nipple stands in front of the base and within its span (x of its side).
    double front = -1e9, lo = 1e9, hi = -1e9;
    for (const auto& q : a[s].base) {
      front = std::max(front, q.z());
      lo = std::min(lo, q.x());
      hi = std::max(hi, q.x());
    }
    EXPECT_GT(a[s].nipple.z(), front) << s;
    EXPECT_GT(a[s].nipple.x(), lo) << s;
    EXPECT_LT(a[s].nipple.x(), hi) << s;
    EXPECT_EQ(a[s].nipple.x() > 0.0, s == 0);  // left is +x
    // The fold is the base's lowest point, below the nipple.
    EXPECT_LT(a[s].fold_y_mm, a[s].nipple.y()) << s;
  }
  p = BodyParams{};
  p.treatment = Treatment::Mastectomy;
  p.treated_both = true;
  const auto m = Phantom(p, BreathingParams{}).breast_truth(0.0, 0.0);
  for (int s = 0; s < 2; ++s) EXPECT_LT(m[s].volume_mm3, 1e3) << s;  // under 1 mL: a hollow
}

TEST(BreastTruth, BreathingChangesTheVolumeSmoothly) {
  // The breathing moves every vertex along its normal, the breast's rim included: the volume
  // counts every triangle the breast moved, so that the rim stays put and the sum does not
  // depend on the origin (a patient's chest lies 1.2 m above it; counting the label's triangles
  // alone, whose rim breathes, once came out at half the volume). Breathing in by 4 mm
  // thickens the breast by that over the breast's extra skin: well under 10 %, and as much as
  // breathing out takes away (first order: within 1 % of the volume).
  const BodyParams p;
  BreathingParams breathing;
  breathing.chest_mm = 8.0;
  const Phantom phantom(p, breathing);
  const auto rest = phantom.breast_truth(0.0, 0.0);
  const auto in = phantom.breast_truth(0.5 * 3.14159265358979, 0.0);
  const auto out = phantom.breast_truth(-0.5 * 3.14159265358979, 0.0);
  for (int s = 0; s < 2; ++s) {
    const double v = rest[s].volume_mm3;
    EXPECT_GT(in[s].volume_mm3, v) << s;
    EXPECT_LT(in[s].volume_mm3, 1.1 * v) << s;
    EXPECT_NEAR(in[s].volume_mm3 - v, v - out[s].volume_mm3, 0.01 * v) << s;
  }
}

TEST(BreastTruth, TheMeasureOnTheReferenceSurfaceFindsTheTruth) {
  // eval::breast_volume on the phantom's own reference surface, over the truth's bases, against
  // the truth's volumes and nipples: two independent computations (signed volumes of the two
  // surfaces; a raster over a wall interpolated from the chest beside the breast). The wall's
  // interpolation is what differs: within 15 % here (docs/clinical.md: thesis7's reference
  // scans are within -1 % to +21 %), the nipple within 3 mm.
  const Phantom phantom(BodyParams{}, BreathingParams{});
  const auto truth = phantom.breast_truth(0.0, 0.0);
  const BodyMesh surface = phantom.reference_surface(0.0, 0.0);
  for (int s = 0; s < 2; ++s) {
    eval::BreastVolumeOptions o;
    o.exclude = {truth[1 - s].base};
    const eval::BreastVolume b =
        eval::breast_volume(surface.vertices, surface.faces, truth[s].base, o);
    EXPECT_NEAR(b.volume_mm3, truth[s].volume_mm3, 0.15 * truth[s].volume_mm3) << s;
    EXPECT_LT((b.nipple - truth[s].nipple).norm(), 3.0) << s;
  }
}

}  // namespace
}  // namespace tb::gt
