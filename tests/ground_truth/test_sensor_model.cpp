// The renderer and the Kinect v1 sensor model against analytic scenes and against the figures
// measured on a real Kinect v1 recording (shared/KINECT.md).
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "ground_truth/body_params.hpp"
#include "ground_truth/kinect_model.hpp"
#include "ground_truth/phantom.hpp"
#include "ground_truth/render.hpp"
#include "pipeline/io/calibration.hpp"
#include "tests/support/surfaces.hpp"

namespace tb::gt {
namespace {

const io::Calibration& calib() {
  static const io::Calibration c = io::kinect_v1_default_calibration();
  return c;
}

BodyMesh sphere_mesh(double radius, const Eigen::Vector3d& centre) {
  const auto s = tb::testing::uv_sphere(radius, 180, 360, centre);
  BodyMesh m;
  m.vertices = s.vertices;
  m.faces = s.faces;
  for (const auto& v : s.vertices)
    m.normals.push_back((v.cast<double>() - centre).normalized().cast<float>());
  m.labels.assign(m.vertices.size(), 1);
  m.albedo.assign(m.vertices.size(), {200, 150, 120});
  return m;
}

TEST(Render, NoiseFreeSphereMatchesExactDepth) {
  const io::CameraModel cam(calib().depth);
  const io::DepthRayTable rays(cam);
  const Eigen::Vector3d c(30.0, -20.0, 900.0);
  const double r = 150.0;
  RenderOutput out;
  out.reset(640, 480);
  rasterize(sphere_mesh(r, c), Eigen::Matrix4d::Identity(), cam, out, true);
  double worst = 0.0;
  int hits = 0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      // Exact: the ray (x, y, 1)·t meets the sphere; t is the depth along z.
      const Eigen::Vector3d d = rays.point(u, v, 1.0f).cast<double>();
      const double b = d.dot(c), a = d.squaredNorm(), disc = b * b - a * (c.squaredNorm() - r * r);
      const float z = out.z[out.index(u, v)];
      if (disc < a * 4.0 * 4.0) continue;  // skip the silhouette rim (within ~4 mm of grazing)
      const double exact = (b - std::sqrt(disc)) / a;
      ASSERT_GT(z, 0.0f) << u << "," << v;
      worst = std::max(worst, std::abs(z - exact));
      ++hits;
    }
  }
  EXPECT_GT(hits, 30000);
  // Facets of 1° on r = 150 mm sag by at most 150·(1 - cos 0.71°) = 0.012 mm; 0.5 mm is the bound.
  EXPECT_LT(worst, 0.5);
}

// synth renders every frame into one buffer per thread and puts the room back by copying only
// the box the body was drawn into: after any sequence of frames, the buffer must hold exactly
// what a fresh copy of the room with that frame drawn over it holds.
TEST(Render, ResetToTheRoomGivesWhatAFreshCopyGives) {
  const io::CameraModel cam(calib().depth);
  const io::DepthRayTable rays(cam);
  SceneParams scene;
  const Eigen::Matrix4d T = T_world_depth_camera(scene).inverse();
  RenderOutput room;
  room.reset(640, 480);
  add_background(scene, T, rays, room);
  auto same = [](const RenderOutput& a, const RenderOutput& b) {
    return a.z == b.z && a.normal == b.normal && a.label == b.label && a.albedo == b.albedo;
  };
  RenderOutput reused;
  const Eigen::Vector3d centres[] = {
      {-200.0, 0.0, 900.0}, {250.0, 120.0, 1100.0}, {0.0, -150.0, 800.0}};
  for (const auto& c : centres) {
    reused.reset_to(room);
    rasterize(sphere_mesh(120.0, c), Eigen::Matrix4d::Identity(), cam, reused, true);
    RenderOutput fresh = room;
    rasterize(sphere_mesh(120.0, c), Eigen::Matrix4d::Identity(), cam, fresh, true);
    EXPECT_TRUE(same(reused, fresh)) << "sphere at " << c.transpose();
  }
  reused.reset_to(room);
  EXPECT_TRUE(same(reused, room));
  // Another room (another camera pose) is copied whole.
  scene.camera_height_mm += 100.0;
  RenderOutput other;
  other.reset(640, 480);
  add_background(scene, T_world_depth_camera(scene).inverse(), rays, other);
  reused.reset_to(other);
  EXPECT_TRUE(same(reused, other));
}

// Posing into a mesh that is reused from frame to frame gives what a fresh pose gives.
TEST(Render, PosingIntoAReusedMeshGivesAFreshPose) {
  Rng rng(5);
  const Phantom phantom(sample_body_params(rng), BreathingParams{});
  BodyMesh reused;
  for (double t : {0.0, 1.3, 2.9}) {
    BodyState s;
    s.breathing_phase = t;
    s.twist_deg = 4.0 * std::sin(t);
    s.elbow_swing_left_deg = 3.0 * t;
    s.step_right_mm = 10.0 * t;
    phantom.pose(s, reused);
    const BodyMesh fresh = phantom.pose(s);
    EXPECT_EQ(reused.vertices, fresh.vertices) << t;
    EXPECT_EQ(reused.normals, fresh.normals) << t;
    EXPECT_EQ(reused.faces, fresh.faces) << t;
    EXPECT_EQ(reused.labels, fresh.labels) << t;
    EXPECT_EQ(reused.albedo, fresh.albedo) << t;
  }
}

TEST(Render, NoiseFreeSensorReturnsExactDepthRoundedToTheMillimetre) {
  const io::CameraModel cam(calib().depth);
  const io::DepthRayTable rays(cam);
  SceneParams scene;  // wall and floor only
  RenderOutput out;
  out.reset(640, 480);
  add_background(scene, T_world_depth_camera(scene).inverse(), rays, out);
  Rng rng(1);
  const cv::Mat d = simulate_depth(out, rays, calib().depth.fx, SensorParams::noise_free(), rng);
  double worst = 0.0;
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      worst = std::max(
          worst, std::abs(d.at<std::uint16_t>(v, u) - static_cast<double>(out.z[out.index(u, v)])));
    }
  }
  EXPECT_LE(worst, 0.5 + 1e-3);
}

TEST(SensorModel, AxialNoiseOnAPlaneAt900mmMatchesTheModelSigma) {
  // A plane through (0, 0, 900) turned 5° about the vertical: its depth spans ~±40 mm over the
  // image, so pixels sample every offset of the 1/8 px disparity grid (on a plane at one exact
  // depth the quantisation error would be that offset's, not the average the model states).
  const io::CameraModel cam(calib().depth);
  const io::DepthRayTable rays(cam);
  const double a = 5.0 * M_PI / 180.0;
  const Eigen::Vector3d n(std::sin(a), 0.0, -std::cos(a)), p0(0, 0, 900);
  RenderOutput plane;
  plane.reset(640, 480);
  for (int v = 0; v < 480; ++v) {
    for (int u = 0; u < 640; ++u) {
      const Eigen::Vector3d ray = rays.point(u, v, 1.0f).cast<double>();
      plane.z[plane.index(u, v)] = static_cast<float>(n.dot(p0) / n.dot(ray));
      plane.normal[plane.index(u, v)] = n.cast<float>();
    }
  }
  SensorParams p = SensorParams::noise_free();
  p.axial_noise = p.quantisation = true;
  Rng rng(3);
  const cv::Mat d = simulate_depth(plane, rays, calib().depth.fx, p, rng);
  double sum = 0, sq = 0, model_var = 0;
  int count = 0;
  for (int v = 100; v < 380; ++v) {  // the central part, where incidence stays below 25°
    for (int u = 150; u < 490; ++u) {
      const double z = plane.z[plane.index(u, v)];
      const Eigen::Vector3f view = -rays.point(u, v, 1.0f).normalized();
      const double theta = std::acos(std::abs(view.cast<double>().dot(n)));
      const double e = d.at<std::uint16_t>(v, u) - z;
      sum += e;
      sq += e * e;
      model_var += std::pow(p.depth_sigma_mm(z, theta), 2);
      ++count;
    }
  }
  const double mean = sum / count, sigma = std::sqrt(sq / count - mean * mean);
  const double model = std::sqrt(model_var / count);
  RecordProperty("measured_sigma_mm", std::to_string(sigma));
  RecordProperty("model_sigma_mm", std::to_string(model));
  std::printf("plane at 900 mm: measured sigma %.3f mm, model %.3f mm\n", sigma, model);
  EXPECT_NEAR(sigma, model, 0.2 * model) << "measured " << sigma << " mm, model " << model << " mm";
  EXPECT_NEAR(mean, 0.0, 0.1);  // unbiased
}

// The measurements of KINECT.md, repeated on a synthetic frame of a person at ~0.85 m in front
// of a wall at 2.62 m.
struct RealRecordingFigures {
  double torso_sigma, wall_sigma, torso_invalid_pct, wall_invalid_pct, band_far, band_near;
};

double patch_residual_sigma(const cv::Mat& d, int u0, int v0) {
  Eigen::MatrixXd A(225, 6);
  Eigen::VectorXd b(225);
  int i = 0;
  for (int y = 0; y < 15; ++y) {
    for (int x = 0; x < 15; ++x, ++i) {
      const double dx = x - 7, dy = y - 7;
      A.row(i) << 1, dx, dy, dx * dx, dx * dy, dy * dy;
      b(i) = d.at<std::uint16_t>(v0 + y, u0 + x);
    }
  }
  const Eigen::VectorXd coef = A.colPivHouseholderQr().solve(b);
  return std::sqrt((A * coef - b).squaredNorm() / (225 - 6));
}

RealRecordingFigures measure_like_kinect_md(std::uint64_t seed) {
  Rng rng(seed);
  const BodyParams body = sample_body_params(rng);
  const Phantom phantom(body, BreathingParams{});
  SceneParams scene;
  scene.camera_height_mm = 0.75 * body.height_mm;
  scene.camera_distance_mm = 965.0;         // chest surface at ~0.85 m
  scene.wall_distance_mm = 2620.0 - 965.0;  // wall at 2.62 m from the camera
  const io::CameraModel cam(calib().depth);
  const io::DepthRayTable rays(cam);
  const Eigen::Matrix4d T_depth_world = T_world_depth_camera(scene).inverse();
  RenderOutput seen;
  seen.reset(640, 480);
  rasterize(phantom.pose(BodyState{}), T_depth_world, cam, seen, true);
  cv::Mat labels(480, 640, CV_8UC1);
  std::copy(seen.label.begin(), seen.label.end(), labels.data);
  add_background(scene, T_depth_world, rays, seen);
  const cv::Mat d = simulate_depth(seen, rays, calib().depth.fx, SensorParams{}, rng);

  RealRecordingFigures f{};
  cv::Mat body_mask = labels > 0, far_from_body;
  cv::dilate(body_mask, far_from_body, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(81, 81)));
  // "Inside the torso silhouette", 12 px in from its outline. The reference recording is of a
  // clothed person, whose clothes bridge the infra-mammary fold; an unclothed ptotic breast
  // occludes the fold and leaves a (real) invalid band beneath it. So the comparable skin is
  // the torso and abdomen without the breasts.
  cv::Mat torso_mask = (labels == 1) | (labels == 7), inside;
  cv::erode(torso_mask, inside, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(25, 25)));
  // Noise: 15x15 patches entirely valid, on the torso (labels 1-3, 7) or on the open wall.
  std::vector<double> torso, wall;
  for (int v = 20; v + 15 < 460; v += 15) {
    for (int u = 20; u + 15 < 620; u += 15) {
      const cv::Rect r(u, v, 15, 15);
      if (cv::countNonZero(d(r)) != 225) continue;
      cv::Mat l = labels(r);
      const bool torso_patch =
          cv::countNonZero((l >= 1) & (l <= 3)) == 225 && cv::countNonZero(inside(r)) == 225;
      const bool wall_patch = cv::countNonZero(far_from_body(r)) == 0 && v < 300;  // not the floor
      if (torso_patch) torso.push_back(patch_residual_sigma(d, u, v));
      if (wall_patch) wall.push_back(patch_residual_sigma(d, u, v));
    }
  }
  auto median = [](std::vector<double> x) {
    std::sort(x.begin(), x.end());
    return x.empty() ? 0.0 : x[x.size() / 2];
  };
  f.torso_sigma = median(torso);
  f.wall_sigma = median(wall);
  const double n_inside = cv::countNonZero(inside);
  f.torso_invalid_pct = 100.0 * cv::countNonZero(inside & (d == 0)) / n_inside;
  cv::Mat open_wall = (far_from_body == 0);
  open_wall.rowRange(300, 480).setTo(0);
  f.wall_invalid_pct = 100.0 * cv::countNonZero(open_wall & (d == 0)) / cv::countNonZero(open_wall);
  // Invalid bands beside the silhouette, per row, on rows through the chest.
  std::vector<double> far_side, near_side;
  for (int v = 140; v < 300; v += 4) {
    int left = -1, right = -1;
    for (int u = 0; u < 640; ++u) {
      if (labels.at<std::uint8_t>(v, u)) {
        if (left < 0) left = u;
        right = u;
      }
    }
    if (left < 40 || right > 600) continue;
    int nl = 0, nr = 0;
    for (int u = left - 1; u >= 0 && d.at<std::uint16_t>(v, u) == 0; --u)
      ++nl;  // projector-far side
    for (int u = right + 1; u < 640 && d.at<std::uint16_t>(v, u) == 0; ++u) ++nr;
    far_side.push_back(nl);
    near_side.push_back(nr);
  }
  f.band_far = median(far_side);
  f.band_near = median(near_side);
  return f;
}

TEST(SensorModel, MatchesTheFiguresMeasuredOnARealKinectWithin30Percent) {
  for (const std::uint64_t seed : {11u, 12u, 13u}) {
    const RealRecordingFigures f = measure_like_kinect_md(seed);
    std::printf(
        "seed %llu: torso sigma %.2f mm, wall sigma %.2f mm, torso invalid %.3f %%, wall invalid "
        "%.2f %%, "
        "band far %.1f px, band near %.1f px\n",
        static_cast<unsigned long long>(seed), f.torso_sigma, f.wall_sigma, f.torso_invalid_pct,
        f.wall_invalid_pct, f.band_far, f.band_near);
    // KINECT.md ranges, widened by ±30 %.
    EXPECT_GE(f.torso_sigma, 0.7 * 1.0);
    EXPECT_LE(f.torso_sigma, 1.3 * 1.2);
    EXPECT_GE(f.wall_sigma, 0.7 * 8.7);
    EXPECT_LE(f.wall_sigma, 1.3 * 9.4);
    EXPECT_LE(f.torso_invalid_pct, 1.3 * 0.1);
    EXPECT_GE(f.wall_invalid_pct, 0.7 * 2.0);
    EXPECT_LE(f.wall_invalid_pct, 1.3 * 6.0);
    EXPECT_GE(f.band_far, 0.7 * 16);
    EXPECT_LE(f.band_far, 1.3 * 26);
    EXPECT_GE(f.band_near, 0.7 * 6);
    EXPECT_LE(f.band_near, 1.3 * 10);
  }
}

}  // namespace
}  // namespace tb::gt
