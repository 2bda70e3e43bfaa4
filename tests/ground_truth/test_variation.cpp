// The diverse preset's parameters: each moves what it says it moves.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "ground_truth/phantom.hpp"
#include "ground_truth/render.hpp"
#include "ground_truth/synth.hpp"
#include "ground_truth/variation.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/camera_model.hpp"

namespace tb::gt {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// The upper arm's axis: through the centroids of its vertices in two thin horizontal slices,
// 150 and 220 mm below the shoulder line (below the shoulder caps, which are labelled as the arm
// down to ~130 mm, and above the elbow, >= 280 mm). A slice of a straight tube has its
// centroid on the axis.
Eigen::Vector3d upper_arm_direction(const BodyMesh& m, const Phantom& ph, BodyPart side) {
  auto slice = [&](double below) {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      if (m.labels[i] != static_cast<std::uint8_t>(side)) continue;
      if (std::abs(m.vertices[i].y() - (ph.y_shoulder() - below)) > 6.0) continue;
      sum += m.vertices[i].cast<double>();
      ++n;
    }
    return Eigen::Vector3d(sum / std::max(n, 1));
  };
  return (slice(220.0) - slice(150.0)).normalized();
}

// A hanging arm stands at its abduction from the vertical, in the frontal plane. The slices
// read 1.4-2.3 deg less: the tube tapers from 1.1 to 0.78 of the arm's radius along the upper
// arm and its path is smoothed into the shoulder, both of which pull a horizontal slice's
// centroid inwards; 3 deg (and 0.05 out of the plane) bounds that.
TEST(Variation, AHangingArmStandsAtItsAbduction) {
  for (const double abduction : {12.0, 25.0, 38.0}) {
    BodyParams p;
    p.arm_left.posture = ArmPosture::Hanging;
    p.arm_left.abduction_deg = abduction;
    p.arm_left.flexion_deg = 0.0;
    p.arm_right = p.arm_left;
    const Phantom ph(p, BreathingParams{});
    const BodyMesh m = ph.pose(BodyState{});
    for (const BodyPart side : {BodyPart::ArmLeft, BodyPart::ArmRight}) {
      const Eigen::Vector3d d = upper_arm_direction(m, ph, side);
      const double angle = std::atan2(std::abs(d.x()), std::abs(d.y())) * kRadToDeg;
      EXPECT_NEAR(angle, abduction, 3.0) << body_part_name(side);
      EXPECT_LT(std::abs(d.z()), 0.05);  // no flexion: in the frontal plane
      // Outward: the left arm (+x) goes to +x as it goes down.
      EXPECT_GT(d.x() * -d.y() * (side == BodyPart::ArmLeft ? 1.0 : -1.0), 0.0);
    }
  }
}

// Elbows pulled back put the elbow behind the torso's coronal plane; elbows out keep it near.
TEST(Variation, ElbowsBackGoBehindTheTorso) {
  auto elbow_z = [](ArmParams arm) {
    BodyParams p;
    p.arm_left = p.arm_right = arm;
    const Phantom ph(p, BreathingParams{});
    const BodyMesh m = ph.pose(BodyState{});
    double z = 1e9;  // the arm's rearmost point
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
      if (m.labels[i] == static_cast<std::uint8_t>(BodyPart::ArmLeft))
        z = std::min(z, static_cast<double>(m.vertices[i].z()));
    }
    return z;
  };
  ArmParams back;
  back.posture = ArmPosture::HipsElbowsBack;
  back.elbow_back_deg = 55.0;
  EXPECT_LT(elbow_z(back), elbow_z(ArmParams{}) - 40.0);
}

// The camera height puts the bust line on the stated row: the breasts' label rows, rendered at
// yaw 0, straddle the row (the breast reaches ~100 mm above the nipple and ~55 below).
TEST(Variation, TheCameraHeightPutsTheChestOnTheStatedRow) {
  const io::Calibration calib = io::kinect_v1_default_calibration();
  const io::CameraModel cam(calib.depth);
  const BodyParams p;
  const Phantom ph(p, BreathingParams{});
  const BodyMesh m = ph.pose(BodyState{});
  for (const CameraHeight family :
       {CameraHeight::ChestTop, CameraHeight::Centre, CameraHeight::HeadInView}) {
    double lo = 0, hi = 0;
    camera_height_rows(family, lo, hi);
    for (const double pitch : {-10.0, 0.0, 10.0}) {
      SceneParams scene;
      scene.camera_distance_mm = 1100.0;
      scene.camera_pitch_deg = pitch;
      const double row = 0.5 * (lo + hi);
      scene.camera_height_mm =
          camera_height_for_row(scene, calib.depth, Eigen::Vector3d(0, ph.y_bust(), 120.0), row);
      RenderOutput out;
      out.reset(calib.depth.width, calib.depth.height);
      rasterize(m, T_world_depth_camera(scene).inverse(), cam, out, true);
      int top = out.height, bottom = -1;
      for (int v = 0; v < out.height; ++v) {
        for (int u = 0; u < out.width; ++u) {
          const auto l = out.label[out.index(u, v)];
          if (l == static_cast<std::uint8_t>(BodyPart::BreastLeft) ||
              l == static_cast<std::uint8_t>(BodyPart::BreastRight)) {
            top = std::min(top, v);
            bottom = std::max(bottom, v);
          }
        }
      }
      EXPECT_LT(top, row) << camera_height_name(family) << " pitch " << pitch;
      EXPECT_GT(bottom, row) << camera_height_name(family) << " pitch " << pitch;
      // The nipple level sits nearer the bottom of the breasts (upper 100 mm, lower 55 mm).
      EXPECT_GT(row - top, bottom - row) << camera_height_name(family) << " pitch " << pitch;
    }
  }
}

// Furniture is drawn where its box is: a box in front of the wall, seen along the optical axis.
TEST(Variation, ASideObjectIsDrawnAtItsDepth) {
  const io::Calibration calib = io::kinect_v1_default_calibration();
  const io::CameraModel cam(calib.depth);
  SceneParams scene;
  scene.camera_pitch_deg = 0.0;
  scene.camera_roll_deg = 0.0;
  SideObject box;
  box.min_corner = Eigen::Vector3d(-200.0, 0.0, -800.0);
  box.max_corner = Eigen::Vector3d(200.0, 2000.0, -500.0);
  scene.objects.push_back(box);
  const auto rays = io::DepthRayTable::shared(cam);
  RenderOutput out;
  out.reset(calib.depth.width, calib.depth.height);
  add_background(scene, T_world_depth_camera(scene).inverse(), *rays, out);
  const auto centre = out.index(static_cast<int>(calib.depth.cx), static_cast<int>(calib.depth.cy));
  EXPECT_NEAR(out.z[centre], scene.camera_distance_mm + 500.0, 0.5);  // the box's front face
  EXPECT_NEAR(out.z[out.index(5, static_cast<int>(calib.depth.cy))],
              scene.camera_distance_mm + scene.wall_distance_mm, 5.0);  // the wall beside it
}

// Clothes at the hips stand off the skin below the waistband, and only there.
TEST(Variation, TheWaistbandMovesTheSurfaceBelowItOnly) {
  BodyParams bare;
  BodyParams dressed = bare;
  dressed.clothing.waistband = true;
  dressed.clothing.waist_height_frac = 0.55;
  dressed.clothing.thickness_mm = 6.0;
  const BodyMesh a = Phantom(bare, BreathingParams{}).pose(BodyState{});
  const BodyMesh b = Phantom(dressed, BreathingParams{}).pose(BodyState{});
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  const double band = 0.55 * bare.height_mm;
  int moved_below = 0, moved_above = 0, below = 0;
  for (std::size_t i = 0; i < a.vertices.size(); ++i) {
    if (a.labels[i] == static_cast<std::uint8_t>(BodyPart::ArmLeft) ||
        a.labels[i] == static_cast<std::uint8_t>(BodyPart::ArmRight))
      continue;  // the hands rest on the cloth's old place
    const double d = (b.vertices[i] - a.vertices[i]).norm();
    if (a.vertices[i].y() < band - 50.0 && a.vertices[i].y() > 0.48 * bare.height_mm) {
      ++below;
      moved_below += d > 5.5 && d < 9.0;  // 6 mm, 8.5 at the band's rim
    } else if (a.vertices[i].y() > band + 5.0) {
      moved_above += d > 1e-3;
    }
  }
  EXPECT_GT(below, 1000);
  EXPECT_EQ(moved_below, below);
  EXPECT_EQ(moved_above, 0);
}

// The diverse preset's draws stay within the ranges its documentation states.
TEST(Variation, TheDiversePresetsDrawsStayInTheirRanges) {
  const Preset& preset = find_preset("diverse");
  EXPECT_GE(preset.patients, 30);
  int families[4] = {0, 0, 0, 0};
  int short_turns = 0;
  for (int i = 0; i < 400; ++i) {
    Rng rng = Rng::derive(7, static_cast<std::uint64_t>(i));
    const Variation v = sample_variation(rng, i);
    ++families[static_cast<int>(v.family)];
    EXPECT_GE(v.bmi, 18.0);
    EXPECT_LE(v.bmi, 40.0);
    EXPECT_GE(v.camera_distance_mm, 800.0);
    EXPECT_LE(v.camera_distance_mm, 1300.0);
    EXPECT_LE(std::abs(v.camera_pitch_deg), 10.0);
    const double range = v.yaw_end_deg - v.yaw_start_deg;
    const bool short_turn = -v.yaw_start_deg < 75.0 || v.yaw_end_deg < 75.0;
    short_turns += short_turn;
    if (!short_turn) {
      EXPECT_GE(range, 150.0);
      EXPECT_LE(range, 200.0);
    }
    EXPECT_GE(std::min(-v.yaw_start_deg, v.yaw_end_deg), 55.0);  // the lateral poses exist
    for (const ArmParams& a : {v.arm_left, v.arm_right}) {
      if (a.posture == ArmPosture::Hanging) {
        EXPECT_GE(a.abduction_deg, 10.0);
        EXPECT_LE(a.abduction_deg, 40.0);
      }
    }
    if (v.family == PostureFamily::Mixed) {
      EXPECT_NE(v.arm_left.posture, v.arm_right.posture);
    }
    if (v.family == PostureFamily::APose) {
      EXPECT_EQ(v.arm_left.posture, ArmPosture::Hanging);
      EXPECT_EQ(v.arm_right.posture, ArmPosture::Hanging);
    }
  }
  for (const int f : families) EXPECT_EQ(f, 100);
  EXPECT_GT(short_turns, 40);  // one in five
  EXPECT_LT(short_turns, 120);
  const auto specs = preset_patients(preset, 1);
  int lo = 1000, hi = 0;
  for (const auto& s : specs) {
    lo = std::min(lo, s.depth_frames);
    hi = std::max(hi, s.depth_frames);
  }
  EXPECT_GE(lo, 40);
  EXPECT_LE(hi, 700);
  // dev and diverse draw different patients from the same seed.
  EXPECT_NE(preset_patients(find_preset("dev"), 1).front().depth_frames,
            specs.front().depth_frames);
}

}  // namespace
}  // namespace tb::gt
