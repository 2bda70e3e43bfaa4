#pragma once

// Anthropometric parameters of one synthetic patient (millimetres, degrees).

#include <string>

#include "ground_truth/rng.hpp"

namespace tb::gt {

enum class Treatment { None, Lumpectomy, Mastectomy };

// How the patient holds her arms during the recording. The thesis's protocol (appendix A) asks for
// the hands on the hips; other recordings show other postures.
enum class ArmPosture {
  HipsElbowsOut,   // hands on the hips, elbows out to the side and 12-26° back
  HipsElbowsBack,  // hands on the hips, elbows pulled back 35-60°
  Hanging,         // the arm hangs down, away from the torso's side by abduction_deg (A-pose)
};
const char* arm_posture_name(ArmPosture posture);

struct ArmParams {
  ArmPosture posture = ArmPosture::HipsElbowsOut;
  double elbow_back_deg = 45.0;  // HipsElbowsBack: the elbow's angle behind the lateral direction
  double abduction_deg = 25.0;   // Hanging: upper arm from the vertical, in the frontal plane
  double flexion_deg = 5.0;      // Hanging: upper arm forward of the frontal plane
  double elbow_bend_deg = 10.0;  // Hanging: forearm bent forward at the elbow
};

// Clothes at the hips: trousers or a skirt whose waistband makes a step in depth and colour.
struct Clothing {
  bool waistband = false;
  double waist_height_frac = 0.55;  // the waistband's top, as a fraction of the stature
  double thickness_mm = 5.0;        // how far the cloth stands off the skin
  double rgb[3] = {40, 50, 80};
};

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
  int cup = 2;  // -1..6 = AA..G (bust - underbust difference); the base
                // generator draws A..E
  BreastParams breast_left;
  BreastParams breast_right;
  double inter_nipple_mm = 190.0;
  double abdomen_protrusion_mm = 15.0;
  double arm_radius_mm = 45.0;  // upper arm; the forearm is 0.75 of it
  double elbow_out_mm = 170.0;  // how far the elbow stands out from the torso side
  Treatment treatment = Treatment::None;
  bool treated_left = true;   // which side the treatment is on
  bool treated_both = false;  // both sides (bilateral mastectomy)
  double lumpectomy_depth_mm = 0.0;
  double lumpectomy_radius_mm = 0.0;
  double skin_rgb[3] = {224, 172, 140};  // albedo, 8-bit sRGB
  double areola_rgb[3] = {170, 105, 90};
  ArmParams arm_left, arm_right;
  Clothing clothing;

  std::string describe() const;
};

// Draws a plausible adult female body. The ranges (approximate 5th–95th percentiles of adult
// women) are from ANSUR II (2012, US Army women: stature 1525–1745 mm, biacromial breadth
// 335–395 mm, chest 815–1080 mm, waist 670–1000 mm, buttock/hip 880–1130 mm) and the CAESAR
// survey for bust/underbust; cup sizes follow the bust–underbust difference (A ≈ 100–125 mm, each
// further cup +25 mm). Breast footprint and projection follow 3D breast-imaging studies (base width
// 110–170 mm, projection 30–90 mm). Treatment rates are illustrative, not epidemiological.
BodyParams sample_body_params(Rng& rng);

// The breasts' shape, asymmetry and the inter-nipple distance for `p.cup` (part of
// sample_body_params; the diverse preset draws them again after changing the cup).
void draw_breasts(Rng& rng, BodyParams& p);

}  // namespace tb::gt
