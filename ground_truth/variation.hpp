#pragma once

// What the `diverse` preset varies beyond the thesis-like presets, drawn per patient: arm
// postures, the camera's placement, the turn's range, body shapes beyond the base ranges,
// clothes at the hips and furniture in the room. The thesis-like presets never call this, so
// what they generate does not change. docs/generator.md lists every range and why.

#include <string>

#include "ground_truth/body_params.hpp"
#include "ground_truth/motion.hpp"
#include "ground_truth/phantom.hpp"
#include "ground_truth/render.hpp"
#include "ground_truth/rng.hpp"
#include "pipeline/io/calibration.hpp"

namespace tb::gt {

// The posture families of the `diverse` preset: patient i gets family i mod 4, so every family
// has a quarter of the patients.
enum class PostureFamily { HipsOut, HipsBack, APose, Mixed };
const char* posture_family_name(PostureFamily family);

// Where the chest lies in the depth image at the frontal pose.
enum class CameraHeight {
  ChestTop,    // the bust line in the top half (rows 100-200 of 480), as the thesis assumes
  Centre,      // the bust line at rows 200-280
  HeadInView,  // the bust line at rows 280-340: the camera sees the head above the shoulders
};
const char* camera_height_name(CameraHeight height);
// The rows of the depth image (480 rows) between which a family puts the bust line.
void camera_height_rows(CameraHeight height, double& row_lo, double& row_hi);

// The `stress` preset's reference scans: what of the torso the "3dMD" scan covers.
enum class ReferenceCoverage {
  Full,           // hips to shoulders, as the other presets
  TorsoOnly,      // the rigid torso, the breasts and the abdomen: no neck, nothing below the hips
  CroppedAtFold,  // from just below the infra-mammary fold up to the shoulders
  MissingSide,    // one side (left or right of the midline, beyond 40 mm) cut away
};
const char* reference_coverage_name(ReferenceCoverage coverage);

// The `stress` preset's bodies besides the female ones of the other presets.
enum class BodyFamily {
  Female,
  FlatChest,  // cup AA, no ptosis: a fold too shallow to see
  Male,       // broad shoulders, narrow hips, no breasts (a chest wall without a fold)
};
const char* body_family_name(BodyFamily family);

struct Variation {
  PostureFamily family = PostureFamily::HipsOut;
  double bmi = 23.0;
  ArmParams arm_left, arm_right;
  double arm_motion_deg = 4.0;  // amplitude of the arms' swing during the turn
  CameraHeight camera_height = CameraHeight::ChestTop;
  double bust_row = 150.0;            // the bust line's target row (depth image)
  double camera_distance_mm = 900.0;  // from the rotation axis, before the operator's fitting
  double camera_pitch_deg = 0.0;      // positive: looking down
  double frame_margin_mm = 25.0;      // the operator's margin at the side borders (< 0: a hand
                                      // or an elbow may leave the frame by that much)
  double yaw_start_deg = -90.0, yaw_end_deg = 90.0;
  // The `stress` preset's knobs (the other presets keep these defaults).
  ReferenceCoverage reference = ReferenceCoverage::Full;
  bool missing_left = true;  // MissingSide: which side is cut away
  BodyFamily body = BodyFamily::Female;
  std::string describe() const;
};

// Draws the variation of one patient; `index` is the patient's index in the preset.
Variation sample_variation(Rng& rng, int index);

// The `stress` preset's draw (docs/generator.md, docs/quality.md): each of the pipeline's
// assumptions broken by a knob drawn per patient — arms hanging 20-60 deg from the torso, the
// camera 1.1-1.5 m away with the hips and thighs in view, references of partial coverage, flat
// and male chests, and (by swapping the turn) the right side first.
Variation sample_stress_variation(Rng& rng, int index);
// A stress body's family over a body drawn by apply_body_variation.
void apply_body_family(const Variation& v, Rng& rng, BodyParams& body);

// Applies the body part of a variation (BMI, cup, arms, clothes, treatment) to a body drawn by
// sample_body_params.
void apply_body_variation(const Variation& v, Rng& rng, BodyParams& body);
// The turn's range and the arms' swing.
void apply_motion_variation(const Variation& v, Rng& rng, MotionParams& motion);
// Furniture beside the patient (none, one or two boxes), clear of her turn.
void add_side_objects(Rng& rng, SceneParams& scene);

// The camera height at which a point of the body frame at rest (yaw 0) projects onto `row` of
// the depth image, for the scene's distance and pitch (pinhole, through the intrinsics).
double camera_height_for_row(const SceneParams& scene, const io::Intrinsics& depth,
                             const Eigen::Vector3d& point_body, double row);

}  // namespace tb::gt
