#pragma once

// Anthropometric parameters of one synthetic patient (millimetres, degrees).

#include <string>

#include "ground_truth/rng.hpp"

namespace tb::gt {

enum class Treatment { None, Lumpectomy, Mastectomy };

struct BreastParams {
  double projection_mm = 55.0;  // how far the breast stands off the chest wall
  double width_mm = 80.0;       // horizontal half-extent of the footprint
  double upper_mm = 100.0;      // nipple to the top of the upper pole
  double lower_mm = 55.0;       // nipple to the infra-mammary fold
  double ptosis = 0.3;          // 0 firm .. 1 strongly ptotic (the lower pole sags over the fold)
  double nipple_drop_mm = 0.0;  // extra vertical offset of this side (asymmetry)
};

struct BodyParams {
  double height_mm = 1640.0;
  double shoulder_width_mm = 365.0;  // biacromial breadth
  double bust_circ_mm = 950.0;       // over the nipples (breasts included)
  double underbust_circ_mm = 790.0;
  double waist_circ_mm = 760.0;
  double hip_circ_mm = 1000.0;
  int cup = 2;                       // 0..4 = A..E (bust - underbust difference)
  BreastParams breast_left;
  BreastParams breast_right;
  double inter_nipple_mm = 190.0;
  double abdomen_protrusion_mm = 15.0;
  double arm_radius_mm = 45.0;       // upper arm; the forearm is 0.75 of it
  double elbow_out_mm = 170.0;       // how far the elbow stands out from the torso side
  Treatment treatment = Treatment::None;
  bool treated_left = true;          // which side the treatment is on
  double lumpectomy_depth_mm = 0.0;
  double lumpectomy_radius_mm = 0.0;
  double skin_rgb[3] = {224, 172, 140};  // albedo, 8-bit sRGB
  double areola_rgb[3] = {170, 105, 90};

  std::string describe() const;
};

// Draws a plausible adult female body. The ranges (approximate 5th–95th percentiles of adult
// women) are from ANSUR II (2012, US Army women: stature 1525–1745 mm, biacromial breadth
// 335–395 mm, chest 815–1080 mm, waist 670–1000 mm, buttock/hip 880–1130 mm) and the CAESAR
// survey for bust/underbust; cup sizes follow the bust–underbust difference (A ≈ 100–125 mm, each
// further cup +25 mm). Breast footprint and projection follow 3D breast-imaging studies (base width
// 110–170 mm, projection 30–90 mm). Treatment rates are illustrative, not epidemiological.
BodyParams sample_body_params(Rng& rng);

}  // namespace tb::gt
