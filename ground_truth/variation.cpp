#include "ground_truth/variation.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <utility>

#include "ground_truth/math_util.hpp"

namespace tb::gt {

const char* posture_family_name(PostureFamily family) {
  switch (family) {
    case PostureFamily::HipsOut:
      return "hips_out";
    case PostureFamily::HipsBack:
      return "hips_back";
    case PostureFamily::APose:
      return "a_pose";
    case PostureFamily::Mixed:
      return "mixed";
  }
  return "unknown";
}

const char* camera_height_name(CameraHeight height) {
  switch (height) {
    case CameraHeight::ChestTop:
      return "chest_top";
    case CameraHeight::Centre:
      return "centre";
    case CameraHeight::HeadInView:
      return "head_in_view";
  }
  return "unknown";
}

void camera_height_rows(CameraHeight height, double& row_lo, double& row_hi) {
  switch (height) {
    case CameraHeight::ChestTop:
      row_lo = 100.0, row_hi = 200.0;
      return;
    case CameraHeight::Centre:
      row_lo = 200.0, row_hi = 280.0;
      return;
    case CameraHeight::HeadInView:
      row_lo = 280.0, row_hi = 340.0;
      return;
  }
}

const char* reference_coverage_name(ReferenceCoverage coverage) {
  switch (coverage) {
    case ReferenceCoverage::Full:
      return "full";
    case ReferenceCoverage::TorsoOnly:
      return "torso_only";
    case ReferenceCoverage::CroppedAtFold:
      return "cropped_at_fold";
    case ReferenceCoverage::MissingSide:
      return "missing_side";
  }
  return "unknown";
}

const char* body_family_name(BodyFamily family) {
  switch (family) {
    case BodyFamily::Female:
      return "female";
    case BodyFamily::FlatChest:
      return "flat_chest";
    case BodyFamily::Male:
      return "male";
  }
  return "unknown";
}

namespace {

// "hanging 30 deg", "hips_elbows_back 49 deg", "hips_elbows_out": the angle the posture draws.
std::string describe_arm(const ArmParams& a) {
  char buf[64];
  if (a.posture == ArmPosture::HipsElbowsOut) return arm_posture_name(a.posture);
  std::snprintf(buf, sizeof(buf), "%s %.0f deg", arm_posture_name(a.posture),
                a.posture == ArmPosture::Hanging ? a.abduction_deg : a.elbow_back_deg);
  return buf;
}

}  // namespace

std::string Variation::describe() const {
  char buf[512];
  std::snprintf(buf, sizeof(buf),
                "posture: %s (left %s, right %s, swing %.1f deg)\n"
                "bmi: %.1f\ncamera: %s, bust line at row %.0f, pitch %.1f deg, %.0f mm "
                "before fitting, margin %.0f mm\nturn: %.1f to %.1f deg\n",
                posture_family_name(family), describe_arm(arm_left).c_str(),
                describe_arm(arm_right).c_str(), arm_motion_deg, bmi,
                camera_height_name(camera_height), bust_row, camera_pitch_deg, camera_distance_mm,
                frame_margin_mm, yaw_start_deg, yaw_end_deg);
  std::string out = buf;
  // The stress knobs, stated only when they are drawn (the other presets' files stay as they were).
  if (reference != ReferenceCoverage::Full)
    out += std::string("reference: ") + reference_coverage_name(reference) +
           (reference == ReferenceCoverage::MissingSide ? (missing_left ? " (left)" : " (right)")
                                                        : "") +
           "\n";
  if (body != BodyFamily::Female)
    out += std::string("body family: ") + body_family_name(body) + "\n";
  return out;
}

namespace {

ArmParams hips_arm(Rng& rng, bool back) {
  ArmParams a;
  a.posture = back ? ArmPosture::HipsElbowsBack : ArmPosture::HipsElbowsOut;
  a.elbow_back_deg = back ? rng.uniform(35.0, 60.0) : 0.0;
  return a;
}

ArmParams hanging_arm(Rng& rng, double abduction_deg) {
  ArmParams a;
  a.posture = ArmPosture::Hanging;
  a.abduction_deg = abduction_deg;
  a.flexion_deg = rng.uniform(-5.0, 15.0);
  a.elbow_bend_deg = rng.uniform(0.0, 30.0);
  return a;
}

}  // namespace

Variation sample_variation(Rng& rng, int index) {
  Variation v;
  v.family = static_cast<PostureFamily>(index % 4);
  switch (v.family) {
    case PostureFamily::HipsOut:
      v.arm_left = hips_arm(rng, false);
      v.arm_right = hips_arm(rng, false);
      break;
    case PostureFamily::HipsBack:
      v.arm_left = hips_arm(rng, true);
      v.arm_right = hips_arm(rng, true);
      break;
    case PostureFamily::APose: {
      const double abduction = rng.uniform(10.0, 40.0);
      v.arm_left = hanging_arm(rng, std::clamp(abduction + rng.uniform(-3.0, 3.0), 10.0, 40.0));
      v.arm_right = hanging_arm(rng, std::clamp(abduction + rng.uniform(-3.0, 3.0), 10.0, 40.0));
      break;
    }
    case PostureFamily::Mixed: {
      const ArmParams hips = hips_arm(rng, rng.chance(0.5));
      const ArmParams hanging = hanging_arm(rng, rng.uniform(10.0, 40.0));
      const bool left_hangs = rng.chance(0.5);
      v.arm_left = left_hangs ? hanging : hips;
      v.arm_right = left_hangs ? hips : hanging;
      break;
    }
  }
  v.arm_motion_deg = rng.uniform(2.0, 10.0);
  v.bmi = rng.uniform(18.0, 40.0);
  v.camera_height = static_cast<CameraHeight>(rng.uniform_int(0, 2));
  double lo = 0.0, hi = 0.0;
  camera_height_rows(v.camera_height, lo, hi);
  // The target sits inside the band by a margin that the drift and breathing cannot cross.
  v.bust_row = rng.uniform(lo + 10.0, hi - 10.0);
  v.camera_distance_mm = rng.uniform(800.0, 1300.0);
  v.camera_pitch_deg = rng.uniform(-10.0, 10.0);
  v.frame_margin_mm = rng.uniform(-30.0, 25.0);
  v.yaw_start_deg = -rng.uniform(75.0, 100.0);
  v.yaw_end_deg = rng.uniform(75.0, 100.0);
  if (rng.chance(0.2)) {
    // She stops short on one side.
    double& end = rng.chance(0.5) ? v.yaw_start_deg : v.yaw_end_deg;
    end = std::copysign(rng.uniform(55.0, 70.0), end);
  }
  return v;
}

Variation sample_stress_variation(Rng& rng, int index) {
  Variation v;
  // Half of them in an A-pose wider than diverse's (the arm 20-60 deg from the torso), a
  // quarter with the hands on the hips, a quarter mixed.
  const int posture = index % 4;
  if (posture < 2) {
    v.family = PostureFamily::APose;
    const double abduction = rng.uniform(20.0, 60.0);
    v.arm_left = hanging_arm(rng, std::clamp(abduction + rng.uniform(-5.0, 5.0), 20.0, 60.0));
    v.arm_right = hanging_arm(rng, std::clamp(abduction + rng.uniform(-5.0, 5.0), 20.0, 60.0));
  } else if (posture == 2) {
    v.family = PostureFamily::HipsOut;
    v.arm_left = hips_arm(rng, false);
    v.arm_right = hips_arm(rng, false);
  } else {
    v.family = PostureFamily::Mixed;
    const bool left_hangs = rng.chance(0.5);
    const ArmParams hips = hips_arm(rng, rng.chance(0.5));
    const ArmParams hanging = hanging_arm(rng, rng.uniform(20.0, 60.0));
    v.arm_left = left_hangs ? hanging : hips;
    v.arm_right = left_hangs ? hips : hanging;
  }
  v.arm_motion_deg = rng.uniform(2.0, 10.0);
  v.bmi = rng.uniform(18.0, 40.0);
  // Far: 1.1-1.5 m with the bust line at mid-height, so the hips and thighs are in view.
  const bool far = rng.chance(0.5);
  v.camera_height = far ? CameraHeight::Centre : static_cast<CameraHeight>(rng.uniform_int(0, 2));
  double lo = 0.0, hi = 0.0;
  camera_height_rows(v.camera_height, lo, hi);
  v.bust_row = far ? rng.uniform(150.0, 200.0) : rng.uniform(lo + 10.0, hi - 10.0);
  v.camera_distance_mm = far ? rng.uniform(1100.0, 1500.0) : rng.uniform(800.0, 1300.0);
  v.camera_pitch_deg = rng.uniform(-10.0, 10.0);
  v.frame_margin_mm = rng.uniform(-10.0, 25.0);
  v.yaw_start_deg = -rng.uniform(75.0, 100.0);
  v.yaw_end_deg = rng.uniform(75.0, 100.0);
  // The categorical knobs by the index, so that every value appears in every 24 patients and
  // in more than one posture.
  if ((index / 3) % 2 == 1) std::swap(v.yaw_start_deg, v.yaw_end_deg);  // the right side first
  v.reference = static_cast<ReferenceCoverage>((index / 4) % 4);
  v.missing_left = index % 2 == 0;
  v.body = index % 6 == 4 ? BodyFamily::FlatChest
                          : (index % 6 == 5 ? BodyFamily::Male : BodyFamily::Female);
  return v;
}

void apply_body_family(const Variation& v, Rng& rng, BodyParams& p) {
  if (v.body == BodyFamily::Female) return;
  p.treatment = Treatment::None;
  p.treated_both = false;
  p.cup = -1;
  p.bust_circ_mm = p.underbust_circ_mm + 112.0 - 25.0;
  draw_breasts(rng, p);
  for (BreastParams* b : {&p.breast_left, &p.breast_right}) b->ptosis = 0.0;
  if (v.body == BodyFamily::Male) {
    // No breasts at all: drawn as a bilateral mastectomy's flat chest wall, on a male build.
    p.treatment = Treatment::Mastectomy;
    p.treated_both = true;
    p.height_mm = rng.uniform(1650.0, 1900.0);
    p.shoulder_width_mm = rng.uniform(390.0, 450.0);
    p.hip_circ_mm = std::max(p.waist_circ_mm * 1.02, p.hip_circ_mm * 0.92);
  }
}

void apply_body_variation(const Variation& v, Rng& rng, BodyParams& p) {
  // Circumferences from the BMI: rough linear fits for adult women (waist, hip and underbust
  // in cm against BMI), enough to span thin to obese torsos; the base draw's scatter stays.
  const double base_mass = (p.underbust_circ_mm - 800.0) / 70.0;
  const double waist_scatter = p.waist_circ_mm - (760.0 + 80.0 * base_mass);
  const double hip_scatter = p.hip_circ_mm - (1000.0 + 60.0 * base_mass);
  p.underbust_circ_mm = 10.0 * (1.45 * v.bmi + 45.0) + rng.normal(0.0, 25.0);
  p.waist_circ_mm =
      std::max(p.underbust_circ_mm * 0.8, 10.0 * (2.1 * v.bmi + 26.0) + 0.5 * waist_scatter);
  p.hip_circ_mm =
      std::max(p.waist_circ_mm * 1.05, 10.0 * (1.75 * v.bmi + 59.0) + 0.5 * hip_scatter);
  const double mass = (p.underbust_circ_mm - 800.0) / 70.0;
  p.abdomen_protrusion_mm =
      std::clamp(rng.normal(12.0 + 12.0 * std::max(0.0, mass), 8.0), 0.0, 70.0);
  p.arm_radius_mm = std::clamp(rng.normal(44.0 + 5.0 * mass, 4.0), 32.0, 70.0);
  p.cup = rng.uniform_int(-1, 6);  // AA..G
  p.bust_circ_mm = p.underbust_circ_mm + 112.0 + 25.0 * p.cup + rng.normal(0.0, 6.0);
  draw_breasts(rng, p);
  if (rng.chance(0.1)) {
    p.treatment = Treatment::Mastectomy;
    p.treated_both = true;
  }
  p.arm_left = v.arm_left;
  p.arm_right = v.arm_right;
  if (rng.chance(0.5)) {
    p.clothing.waistband = true;
    p.clothing.waist_height_frac = rng.uniform(0.50, 0.58);
    p.clothing.thickness_mm = rng.uniform(3.0, 10.0);
    for (double& c : p.clothing.rgb) c = rng.uniform(20.0, 160.0);
  }
}

void apply_motion_variation(const Variation& v, Rng& rng, MotionParams& m) {
  m.yaw_start_deg = v.yaw_start_deg;
  m.yaw_end_deg = v.yaw_end_deg;
  m.elbow_swing_left_deg = SmoothSignal::random(rng, v.arm_motion_deg, 0.05, 0.4);
  m.elbow_swing_right_deg = SmoothSignal::random(rng, v.arm_motion_deg, 0.05, 0.4);
}

void add_side_objects(Rng& rng, SceneParams& scene) {
  const int n = rng.uniform_int(0, 2);
  for (int i = 0; i < n; ++i) {
    // Beside her (|x| >= 650 mm from the axis, beyond her elbows while she turns) and behind
    // the axis, in front of the wall.
    SideObject box;
    const double side = rng.chance(0.5) ? 1.0 : -1.0;
    const double w = rng.uniform(300.0, 700.0), d = rng.uniform(300.0, 600.0);
    const double x0 = rng.uniform(650.0, 1100.0);
    const double z_back = -rng.uniform(300.0, std::max(400.0, scene.wall_distance_mm - d - 100.0));
    box.min_corner = Eigen::Vector3d(side > 0 ? x0 : -x0 - w, 0.0, z_back);
    box.max_corner = Eigen::Vector3d(side > 0 ? x0 + w : -x0, rng.uniform(700.0, 1900.0),
                                     std::min(z_back + d, -250.0));
    for (double& c : box.rgb) c = rng.uniform(60.0, 220.0);
    scene.objects.push_back(box);
  }
}

double camera_height_for_row(const SceneParams& scene, const io::Intrinsics& depth,
                             const Eigen::Vector3d& point_body, double row) {
  auto row_at = [&](double height) {
    SceneParams s = scene;
    s.camera_height_mm = height;
    const Eigen::Vector4d p = T_world_depth_camera(s).inverse() * point_body.homogeneous();
    return depth.cy + depth.fy * p.y() / p.z();
  };
  // A higher camera sees the point lower in the image: the row grows with the height.
  double lo = 0.0, hi = 3000.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (row_at(mid) < row ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace tb::gt
