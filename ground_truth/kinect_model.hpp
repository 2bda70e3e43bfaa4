#pragma once

// The Kinect v1 depth sensor model (shared/KINECT.md): structured light with a projector 75 mm
// to the right of the IR camera, disparity in 1/8 px steps, axial and lateral noise after
// Nguyen, Izadi & Lovell (2012), projector shadow, the correlation window's invalid band and
// flying pixels at depth edges, dropout at grazing incidence and speckle holes. Every effect can
// be switched off and its strength set; with all off the output is the exact depth rounded to mm.

#include <opencv2/core.hpp>

#include "ground_truth/render.hpp"
#include "ground_truth/rng.hpp"

namespace tb::gt {

struct SensorParams {
  double baseline_mm = 75.0;          // IR projector to IR camera, along +x
  double disparity_focal_px = 580.0;  // focal length of the disparity computation
  bool quantisation = true;
  double subpixel_steps = 8.0;  // disparity resolution 1/8 px
  bool axial_noise = true;
  // Scale on Nguyen et al.'s σz. Their curve (1.6 mm at 0.85 m) sits above the residual noise
  // measured on a real recording with 15×15 quadratic fits (1.0–1.2 mm at 0.82–0.87 m, 8.7–9.4 mm
  // at 2.62 m, quantisation included); 0.62 puts both within those ranges.
  double axial_scale = 0.62;
  bool lateral_noise = true;
  double lateral_scale = 1.0;  // scale on σL = 0.8 + 0.035·θ/(π/2 − θ) px
  int lateral_cell_px = 8;     // correlation length of the lateral displacement field
  bool projector_shadow = true;
  // The correlation window still matches where the wall's dots start again, so a real shadow
  // band is narrower than pinhole theory (KINECT.md: 16–26 px measured vs ~31 px in theory).
  double shadow_recovered_px = 9.0;
  bool edge_band = true;  // far surface beside a depth edge: the window straddles it
  double edge_band_min_px = 6.0;
  double edge_band_max_px = 10.0;
  double edge_jump_mm = 40.0;  // a depth step above this (or 4 % of depth) is an edge
  bool flying_pixels = true;
  double flying_probability = 0.35;  // per edge pixel on the near side
  bool grazing_dropout = true;
  double grazing_start_deg = 74.0;  // dropout probability ramps from here ...
  double grazing_end_deg = 84.0;    // ... to certain (ICL-NUIM drops beyond ~82°)
  bool speckle_holes = true;
  double speckle_fraction = 0.04;  // invalid fraction at speckle_reference_mm (open wall: 2–6 %)
  double speckle_reference_mm = 2620.0;
  double speckle_exponent = 4.0;  // grows steeply with distance (< 0.1 % on a torso at 0.85 m)
  double min_range_mm = 500.0;
  double max_range_mm = 4500.0;

  // All effects off: the exact depth, rounded to the millimetre.
  static SensorParams noise_free();
  // The model's standard deviation of depth (mm) at depth z and incidence θ for the axial noise
  // and the quantisation together (what a plane fit measures).
  double depth_sigma_mm(double z_mm, double incidence_rad) const;
  double axial_sigma_mm(double z_mm, double incidence_rad) const;
};

// The depth frame (CV_16UC1, mm, 0 = no data) a Kinect v1 would deliver for the clean render
// `seen` (depth camera, background included; `focal_px` its horizontal focal length).
//
// The projector shadow is found along each image row, which is (near enough) the epipolar line
// of a projector displaced along x: every seen point maps to the projector column
// u - focal·baseline/z; along each projector column the nearest surface is lit and anything
// farther behind it is in shadow. Only surfaces the camera sees can cast shadows — with 75 mm of
// baseline, the occluder of a shadow on the wall is always the body in front of it.
cv::Mat simulate_depth(const RenderOutput& seen, const io::DepthRayTable& rays, double focal_px,
                       const SensorParams& params, Rng& rng);

}  // namespace tb::gt
