#include "ground_truth/motion.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ground_truth/math_util.hpp"

namespace tb::gt {

SmoothSignal SmoothSignal::random(Rng& rng, double amplitude, double f_lo_hz, double f_hi_hz) {
  SmoothSignal s;
  s.amplitude = amplitude;
  for (int i = 0; i < 3; ++i) {
    s.freq_hz[static_cast<std::size_t>(i)] = rng.uniform(f_lo_hz, f_hi_hz);
    s.phase[static_cast<std::size_t>(i)] = rng.uniform(0.0, 2 * kPi);
  }
  return s;
}

double SmoothSignal::at(double t) const {
  double v = 0.0;
  for (std::size_t i = 0; i < 3; ++i) v += std::sin(2 * kPi * freq_hz[i] * t + phase[i]);
  return amplitude * v / 3.0;
}

MotionParams sample_motion(Rng& rng, double duration_s) {
  MotionParams m;
  m.duration_s = duration_s;
  m.yaw_start_deg = -rng.uniform(84.0, 96.0);
  m.yaw_end_deg = rng.uniform(84.0, 96.0);
  m.hold_start_s = std::min(rng.uniform(0.3, 1.2), 0.06 * duration_s);
  m.hold_end_s = std::min(rng.uniform(0.3, 1.2), 0.06 * duration_s);
  const int n_hes = rng.uniform_int(0, 3);
  for (int i = 0; i < n_hes; ++i) {
    m.hesitations.push_back(
        {rng.uniform(0.15, 0.85) * duration_s, rng.uniform(0.4, 1.4), rng.uniform(0.5, 0.92)});
  }
  m.speed_wobble = SmoothSignal::random(rng, rng.uniform(0.15, 0.35), 0.05, 0.3);
  m.drift_x_mm = SmoothSignal::random(rng, rng.uniform(10.0, 50.0), 0.02, 0.12);
  m.drift_z_mm = SmoothSignal::random(rng, rng.uniform(10.0, 50.0), 0.02, 0.12);
  m.pitch_deg = SmoothSignal::random(rng, rng.uniform(0.5, 3.5), 0.03, 0.2);
  m.roll_deg = SmoothSignal::random(rng, rng.uniform(0.5, 3.5), 0.03, 0.2);
  m.twist_deg = SmoothSignal::random(rng, rng.uniform(1.0, 5.0), 0.05, 0.3);
  m.breathing_hz = rng.uniform(0.2, 1.0 / 3.0);
  m.breathing_phase0 = rng.uniform(0.0, 2 * kPi);
  m.elbow_swing_left_deg = SmoothSignal::random(rng, rng.uniform(2.0, 6.0), 0.05, 0.4);
  m.elbow_swing_right_deg = SmoothSignal::random(rng, rng.uniform(2.0, 6.0), 0.05, 0.4);
  for (auto& side : m.hand_slip_mm) {
    for (auto& axis : side) axis = SmoothSignal::random(rng, rng.uniform(3.0, 12.0), 0.05, 0.3);
  }
  m.step_amplitude_mm = rng.uniform(15.0, 45.0);
  m.steps = rng.uniform_int(5, 11);
  return m;
}

Motion::Motion(const MotionParams& params, double pivot_height_mm)
    : p_(params), pivot_(pivot_height_mm) {
  const int n = static_cast<int>(std::ceil(p_.duration_s / dt_)) + 2;
  cumulative_.assign(static_cast<std::size_t>(n), 0.0);
  const double t0 = p_.hold_start_s, t1 = p_.duration_s - p_.hold_end_s;
  const double ramp = std::min(1.5, 0.12 * p_.duration_s);  // speeding up and slowing down
  for (int i = 1; i < n; ++i) {
    const double t = (i - 0.5) * dt_;
    // Speed: ramps up and down at the ends of the turn, wobbles, dips at hesitations; never < 0.
    double speed = smoothstep(t0, t0 + ramp, t) * (1.0 - smoothstep(t1 - ramp, t1, t));
    speed *= std::max(0.05, 1.0 + p_.speed_wobble.at(t));
    for (const auto& h : p_.hesitations) {
      speed *= 1.0 - h.depth * std::exp(-std::pow((t - h.t_s) / h.width_s, 2.0));
    }
    cumulative_[static_cast<std::size_t>(i)] =
        cumulative_[static_cast<std::size_t>(i - 1)] + std::max(0.0, speed) * dt_;
  }
}

double Motion::progress(double t) const {
  const double x = std::clamp(t / dt_, 0.0, static_cast<double>(cumulative_.size() - 1));
  const auto i = static_cast<std::size_t>(std::floor(x));
  const std::size_t j = std::min(i + 1, cumulative_.size() - 1);
  const double c =
      cumulative_[i] + (x - static_cast<double>(i)) * (cumulative_[j] - cumulative_[i]);
  return c / std::max(1e-12, cumulative_.back());
}

double Motion::yaw_deg(double t) const {
  return p_.yaw_start_deg + (p_.yaw_end_deg - p_.yaw_start_deg) * progress(t);
}

double Motion::breathing_phase(double t) const {
  return std::fmod(p_.breathing_phase0 + 2 * kPi * p_.breathing_hz * t, 2 * kPi);
}

Eigen::Matrix4d Motion::T_world_body(double t) const {
  const double d2r = kPi / 180.0;
  Eigen::Affine3d T = Eigen::Translation3d(p_.drift_x_mm.at(t), 0.0, p_.drift_z_mm.at(t)) *
                      Eigen::Translation3d(0.0, pivot_, 0.0) *
                      Eigen::AngleAxisd(p_.roll_deg.at(t) * d2r, Eigen::Vector3d::UnitZ()) *
                      Eigen::AngleAxisd(p_.pitch_deg.at(t) * d2r, Eigen::Vector3d::UnitX()) *
                      Eigen::Translation3d(0.0, -pivot_, 0.0) *
                      Eigen::AngleAxisd(yaw_deg(t) * d2r, Eigen::Vector3d::UnitY());
  return T.matrix();
}

BodyState Motion::state(double t) const {
  BodyState s;
  s.breathing_phase = breathing_phase(t);
  s.twist_deg = p_.twist_deg.at(t);
  s.elbow_swing_left_deg = p_.elbow_swing_left_deg.at(t);
  s.elbow_swing_right_deg = p_.elbow_swing_right_deg.at(t);
  for (int k = 0; k < 3; ++k) {
    s.hand_offset_left[k] = p_.hand_slip_mm[0][k].at(t);
    s.hand_offset_right[k] = p_.hand_slip_mm[1][k].at(t);
  }
  const double phase = kPi * p_.steps * progress(t);
  s.step_left_mm = p_.step_amplitude_mm * std::sin(phase);
  s.step_right_mm = -p_.step_amplitude_mm * std::sin(phase);
  return s;
}

}  // namespace tb::gt
