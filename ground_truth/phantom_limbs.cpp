// The phantom's arms (hanging, or hands on hips by two-bone IK), legs and head: tubes and an
// ellipsoid around the torso that phantom.cpp builds (docs/generator.md).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "ground_truth/body_mesh_util.hpp"
#include "ground_truth/math_util.hpp"
#include "ground_truth/phantom.hpp"

namespace tb::gt {
using detail::resample;
using detail::rgb;
using detail::smooth_path;
using detail::tube;

BodyMesh Phantom::arm(int side, const BodyState& s) const {
  const double sx = side == 0 ? 1.0 : -1.0;
  const Eigen::Vector3d shoulder(sx * (p_.shoulder_width_mm / 2.0 - 28.0), y_shoulder_ - 38.0,
                                 -8.0);
  const Section waist = section(0.60 * H_);
  const Eigen::Vector3d hand =
      Eigen::Vector3d(sx * (waist.a + 0.42 * p_.arm_radius_mm), 0.60 * H_, 8.0) +
      (side == 0 ? s.hand_offset_left : s.hand_offset_right);
  const double l1 = 0.188 * H_, l2 = 0.145 * H_;
  const ArmParams& ap = side == 0 ? p_.arm_left : p_.arm_right;
  const double swing_deg = side == 0 ? s.elbow_swing_left_deg : s.elbow_swing_right_deg;
  if (ap.posture == ArmPosture::Hanging) return hanging_arm(side, shoulder, ap, swing_deg);
  // Two-bone IK: the elbow on the circle of solutions, on the side of the pole: out to the side
  // and 12-26° back (more lateral the further the elbow stands out), as hands on hips hold it.
  // Pointed further back, the elbows hide behind the torso as she turns and the closest depth
  // class stays on the chest; with the arm ahead of the chest from ~25° on, as the thesis
  // describes ("for a lateral view, the closest body part will usually be the arm"), the
  // thesis's pose rule works (docs/tuning.md, "Choices the code cites").
  Eigen::Vector3d d = hand - shoulder;
  double dist = std::min(d.norm(), 0.98 * (l1 + l2));
  const Eigen::Vector3d dir = d.normalized();
  const double along = (l1 * l1 - l2 * l2 + dist * dist) / (2.0 * dist);
  const double radius = std::sqrt(std::max(0.0, l1 * l1 - along * along));
  const double out = std::clamp((p_.elbow_out_mm - 100.0) / 150.0, 0.0, 1.0);
  Eigen::Vector3d pole =
      Eigen::Vector3d(sx * (0.8 + 0.2 * out), 0.0, -(0.45 - 0.3 * out)).normalized();
  if (ap.posture == ArmPosture::HipsElbowsBack) {
    const double back = ap.elbow_back_deg * kPi / 180.0;
    pole = Eigen::Vector3d(sx * std::cos(back), 0.0, -std::sin(back));
  }
  pole = (pole - pole.dot(dir) * dir).normalized();
  pole = Eigen::AngleAxisd(swing_deg * kPi / 180.0, dir) * pole;
  const Eigen::Vector3d elbow = shoulder + along * dir + radius * pole;
  const Eigen::Vector3d wrist = shoulder + dir * dist;
  const Eigen::Vector3d fingertips =
      wrist + Eigen::Vector3d(-sx * 0.35, -0.55, 0.75).normalized() * 85.0;
  return arm_tube(side, shoulder, elbow, wrist, fingertips);
}

// The arm hanging down beside the torso (A-pose): the upper arm at `abduction_deg` (plus the
// swing of the moment) from the vertical in the frontal plane and `flexion_deg` forward, the
// forearm bent forward at the elbow. A small abduction lays the arm against the torso's side.
BodyMesh Phantom::hanging_arm(int side, const Eigen::Vector3d& shoulder, const ArmParams& ap,
                              double swing_deg) const {
  const double sx = side == 0 ? 1.0 : -1.0, d2r = kPi / 180.0;
  const double l1 = 0.188 * H_, l2 = 0.145 * H_;
  const double a = (ap.abduction_deg + swing_deg) * d2r, f = ap.flexion_deg * d2r;
  const Eigen::Vector3d upper =
      Eigen::Vector3d(sx * std::sin(a) * std::cos(f), -std::cos(a) * std::cos(f), std::sin(f))
          .normalized();
  const Eigen::Vector3d elbow = shoulder + l1 * upper;
  const Eigen::Vector3d forward = (Eigen::Vector3d::UnitZ() - upper.z() * upper).normalized();
  const double b = ap.elbow_bend_deg * d2r;
  const Eigen::Vector3d fore = (std::cos(b) * upper + std::sin(b) * forward).normalized();
  const Eigen::Vector3d wrist = elbow + l2 * fore;
  const Eigen::Vector3d fingertips =
      wrist + (fore + Eigen::Vector3d(-sx * 0.15, 0.0, 0.1)).normalized() * 85.0;
  return arm_tube(side, shoulder, elbow, wrist, fingertips);
}

BodyMesh Phantom::arm_tube(int side, const Eigen::Vector3d& shoulder, const Eigen::Vector3d& elbow,
                           const Eigen::Vector3d& wrist, const Eigen::Vector3d& fingertips) const {
  const double sx = side == 0 ? 1.0 : -1.0;
  const double r = p_.arm_radius_mm;
  const std::vector<Eigen::Vector3d> ctrl = {shoulder + Eigen::Vector3d(-sx * 20.0, 25.0, 0.0),
                                             shoulder,
                                             shoulder + 0.5 * (elbow - shoulder),
                                             elbow,
                                             elbow + 0.5 * (wrist - elbow),
                                             wrist,
                                             fingertips};
  const std::vector<double> radii = {1.05 * r, 1.1 * r, r, 0.78 * r, 0.78 * r, 0.55 * r, 0.45 * r};
  std::vector<double> dense_r, rr;
  const auto dense = smooth_path(ctrl, 8, radii, dense_r);
  std::vector<Eigen::Vector3d> path;
  resample(dense, dense_r, 100.0 / res_.arm_rings_per_100mm, path, rr);
  std::vector<double> flatten(path.size(), 1.0);
  for (std::size_t i = 0; i < path.size(); ++i) {
    if ((path[i] - wrist).norm() < 90.0 && (path[i] - fingertips).norm() < 95.0)
      flatten[i] = 0.45;  // hand
  }
  return tube(path, rr, res_.arm_segments,
              static_cast<std::uint8_t>(side == 0 ? BodyPart::ArmLeft : BodyPart::ArmRight),
              rgb(p_.skin_rgb, 0.97), flatten);
}

BodyMesh Phantom::leg(int side, const BodyState& s) const {
  const double sx = side == 0 ? 1.0 : -1.0;
  const double step = side == 0 ? s.step_left_mm : s.step_right_mm;
  const Eigen::Vector3d hip(sx * 0.085 * H_, 0.47 * H_, -5.0),
      knee(sx * 0.075 * H_, 0.285 * H_, 15.0 + step),
      ankle(sx * 0.07 * H_, 0.05 * H_, -5.0 + 1.3 * step);
  const double cloth = p_.clothing.waistband ? p_.clothing.thickness_mm : 0.0;
  const double r = std::sqrt(p_.hip_circ_mm / 1000.0) * 85.0;
  const std::vector<double> radii = {r + cloth, 0.82 * r + cloth, 0.6 * r + cloth, 0.62 * r + cloth,
                                     0.42 * r + cloth};
  std::vector<double> dense_r, rr;
  const auto dense = smooth_path(
      {hip, hip + 0.5 * (knee - hip), knee, knee + 0.5 * (ankle - knee), ankle}, 6, radii, dense_r);
  std::vector<Eigen::Vector3d> path;
  resample(dense, dense_r, 6.0, path, rr);
  BodyMesh m = tube(path, rr, 24, static_cast<std::uint8_t>(BodyPart::Legs),
                    p_.clothing.waistband ? rgb(p_.clothing.rgb) : rgb(p_.skin_rgb, 0.95),
                    std::vector<double>(path.size(), 1.0));
  const Eigen::Matrix3d twist =
      Eigen::AngleAxisd(s.twist_deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  for (auto& v : m.vertices) v = (twist * v.cast<double>()).cast<float>();
  for (auto& n : m.normals) n = (twist * n.cast<double>()).cast<float>();
  return m;
}

BodyMesh Phantom::head() const {
  BodyMesh m;
  const Eigen::Vector3d c(0.0, 0.935 * H_, 14.0);
  const Eigen::Vector3d radii = Eigen::Vector3d(74.0, 112.0, 94.0) * (H_ / 1630.0);
  const double hair[3] = {60, 42, 30};
  const int R = res_.head_rings, S = res_.head_segments;
  for (int i = 0; i <= R; ++i) {
    const double th = kPi * i / R;
    for (int j = 0; j < S; ++j) {
      const double ph = 2 * kPi * j / S;
      const Eigen::Vector3d unit(std::sin(th) * std::sin(ph), std::cos(th),
                                 std::sin(th) * std::cos(ph));
      const Eigen::Vector3d p = c + unit.cwiseProduct(radii);
      m.vertices.push_back(p.cast<float>());
      m.normals.push_back(unit.cwiseQuotient(radii).normalized().cast<float>());
      m.labels.push_back(static_cast<std::uint8_t>(BodyPart::NeckHead));
      const bool is_hair = unit.y() > 0.35 || (unit.z() < -0.2 && unit.y() > -0.5);
      m.albedo.push_back(is_hair ? rgb(hair) : rgb(p_.skin_rgb));
    }
  }
  for (int i = 0; i < R; ++i) {
    for (int j = 0; j < S; ++j) {
      const int a = i * S + j, b = i * S + (j + 1) % S;
      m.faces.emplace_back(a, a + S, b);
      m.faces.emplace_back(b, a + S, b + S);
    }
  }
  return m;
}

}  // namespace tb::gt
