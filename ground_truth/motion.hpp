#pragma once

// The recording protocol (thesis appendix A, §4.1.2): one continuous turn between the two
// lateral views, as smoothly as the patient can — which is never perfectly: the speed varies,
// she hesitates, her centre of mass drifts, she tilts and twists a little, breathes, moves her
// arms and steps with her legs.

#include <Eigen/Core>
#include <array>
#include <vector>

#include "ground_truth/phantom.hpp"
#include "ground_truth/rng.hpp"

namespace tb::gt {

// A smooth random signal: a sum of three sinusoids of random low frequencies and phases,
// normalised so that |value| <= amplitude.
struct SmoothSignal {
  double amplitude = 0.0;
  std::array<double, 3> freq_hz{};
  std::array<double, 3> phase{};
  static SmoothSignal random(Rng& rng, double amplitude, double f_lo_hz, double f_hi_hz);
  double at(double t_s) const;
};

struct MotionParams {
  double duration_s = 30.0;
  double yaw_start_deg = -90.0;  // the patient's left side towards the camera
  double yaw_end_deg = 90.0;     // the right side
  double hold_start_s = 0.8;     // standing still before the turn starts
  double hold_end_s = 0.8;
  struct Hesitation {
    double t_s, width_s, depth;  // depth 0..1 of the speed dip
  };
  std::vector<Hesitation> hesitations;
  SmoothSignal speed_wobble;            // relative speed variation
  SmoothSignal drift_x_mm, drift_z_mm;  // centre-of-mass drift (≤ 50 mm)
  SmoothSignal pitch_deg, roll_deg;     // tilt (≤ 5°)
  SmoothSignal twist_deg;               // hips against the rigid torso (≤ 5°)
  double breathing_hz = 0.25;           // 0.2–0.33 Hz
  double breathing_phase0 = 0.0;
  SmoothSignal elbow_swing_left_deg, elbow_swing_right_deg;
  SmoothSignal hand_slip_mm[2][3];
  double step_amplitude_mm = 30.0;
  int steps = 8;
};

MotionParams sample_motion(Rng& rng, double duration_s);

// The rigid pose and the non-rigid state of the body over time.
class Motion {
 public:
  explicit Motion(const MotionParams& params, double pivot_height_mm);

  const MotionParams& params() const { return p_; }
  double yaw_deg(double t_s) const;
  // Rigid pose of the torso: body frame -> world (the body frame at rest, yaw 0).
  Eigen::Matrix4d T_world_body(double t_s) const;
  BodyState state(double t_s) const;
  double breathing_phase(double t_s) const;

 private:
  double progress(double t_s) const;  // 0..1 along the turn

  MotionParams p_;
  double pivot_;
  std::vector<double> cumulative_;  // integral of the speed profile on a 10 ms grid
  double dt_ = 0.01;
};

}  // namespace tb::gt
