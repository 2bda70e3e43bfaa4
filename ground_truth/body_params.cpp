#include "ground_truth/body_params.hpp"

#include <algorithm>
#include <cstdio>

namespace tb::gt {

const char* arm_posture_name(ArmPosture posture) {
  switch (posture) {
    case ArmPosture::HipsElbowsOut:
      return "hips_elbows_out";
    case ArmPosture::HipsElbowsBack:
      return "hips_elbows_back";
    case ArmPosture::Hanging:
      return "hanging";
  }
  return "unknown";
}

std::string BodyParams::describe() const {
  static const char* kCups[] = {"AA", "A", "B", "C", "D", "E", "F", "G"};
  const char* t = treatment == Treatment::None         ? "none"
                  : treatment == Treatment::Lumpectomy ? "lumpectomy"
                                                       : "mastectomy";
  char buf[512];
  std::snprintf(
      buf, sizeof(buf),
      "height %.0f mm, shoulders %.0f, bust %.0f / underbust %.0f / waist %.0f / hip %.0f, "
      "cup %s, ptosis %.2f/%.2f, abdomen +%.0f, arm r %.0f, elbow out %.0f, treatment %s%s",
      height_mm, shoulder_width_mm, bust_circ_mm, underbust_circ_mm, waist_circ_mm, hip_circ_mm,
      kCups[std::clamp(cup, -1, 6) + 1], breast_left.ptosis, breast_right.ptosis,
      abdomen_protrusion_mm, arm_radius_mm, elbow_out_mm, t,
      treatment == Treatment::None ? ""
      : treated_both               ? " (both)"
      : treated_left               ? " (left)"
                                   : " (right)");
  return buf;
}

void draw_breasts(Rng& rng, BodyParams& p) {
  BreastParams base;
  base.projection_mm = 34.0 + 11.0 * p.cup + rng.normal(0.0, 4.0);
  base.width_mm = 62.0 + 5.0 * p.cup + rng.normal(0.0, 4.0);
  base.upper_mm = 85.0 + 6.0 * p.cup + rng.normal(0.0, 6.0);
  base.lower_mm = 42.0 + 6.0 * p.cup + rng.normal(0.0, 4.0);
  base.ptosis = std::clamp(0.15 + 0.12 * p.cup + rng.normal(0.0, 0.12), 0.0, 1.0);
  p.breast_left = base;
  p.breast_right = base;
  // Left–right asymmetry: a few percent of volume, a few millimetres of height.
  for (BreastParams* b : {&p.breast_left, &p.breast_right}) {
    b->projection_mm *= 1.0 + rng.normal(0.0, 0.05);
    b->width_mm *= 1.0 + rng.normal(0.0, 0.03);
    b->nipple_drop_mm = rng.normal(0.0, 4.0);
    b->ptosis = std::clamp(b->ptosis + rng.normal(0.0, 0.05), 0.0, 1.0);
  }
  p.inter_nipple_mm = std::clamp(rng.normal(185.0 + 4.0 * p.cup, 12.0), 150.0, 240.0);
}

BodyParams sample_body_params(Rng& rng) {
  BodyParams p;
  p.height_mm = std::clamp(rng.normal(1630.0, 65.0), 1500.0, 1780.0);
  const double scale = p.height_mm / 1630.0;
  p.shoulder_width_mm = std::clamp(rng.normal(365.0, 18.0) * std::sqrt(scale), 325.0, 405.0);
  p.underbust_circ_mm = std::clamp(rng.normal(800.0, 70.0), 680.0, 1000.0);
  p.cup = rng.uniform_int(0, 4);
  p.bust_circ_mm = p.underbust_circ_mm + 112.0 + 25.0 * p.cup + rng.normal(0.0, 6.0);
  // Waist and hips correlate with the underbust (body mass).
  const double mass = (p.underbust_circ_mm - 800.0) / 70.0;
  p.waist_circ_mm = std::clamp(760.0 + 80.0 * mass + rng.normal(0.0, 45.0), 620.0, 1050.0);
  p.hip_circ_mm = std::clamp(1000.0 + 60.0 * mass + rng.normal(0.0, 45.0), 860.0, 1250.0);
  p.abdomen_protrusion_mm =
      std::clamp(rng.normal(12.0 + 12.0 * std::max(0.0, mass), 8.0), 0.0, 45.0);

  draw_breasts(rng, p);

  const double t = rng.uniform();
  p.treated_left = rng.chance(0.5);
  if (t < 0.45) {
    p.treatment = Treatment::Lumpectomy;  // breast-conserving surgery: a local volume loss
    p.lumpectomy_depth_mm = rng.uniform(6.0, 16.0);
    p.lumpectomy_radius_mm = rng.uniform(18.0, 32.0);
  } else if (t < 0.60) {
    p.treatment = Treatment::Mastectomy;  // one flat side
  }

  p.arm_radius_mm = std::clamp(rng.normal(44.0 + 5.0 * mass, 4.0), 34.0, 60.0);
  p.elbow_out_mm = rng.uniform(120.0, 220.0);

  // Skin albedo: a tone between light and dark (sRGB), with the areola darker and redder.
  const double tone = rng.uniform();
  const double light[3] = {236, 196, 170}, dark[3] = {120, 80, 58};
  for (int c = 0; c < 3; ++c) {
    p.skin_rgb[c] = light[c] + (dark[c] - light[c]) * tone + rng.normal(0.0, 4.0);
    p.areola_rgb[c] = p.skin_rgb[c] * (c == 0 ? 0.78 : 0.66);
  }
  return p;
}

}  // namespace tb::gt
