#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "pipeline/io/calibration.hpp"
#include "pipeline/io/camera_model.hpp"

namespace tb::io {
namespace {

Intrinsics simple(std::array<double, 5> dist = {}) {
  return Intrinsics{640, 480, 500.0, 400.0, 320.0, 240.0, dist};
}

TEST(CameraModel, PinholeProjectionMatchesHandComputation) {
  const CameraModel cam(simple());
  // u = fx x/z + cx = 500 * 100/1000 + 320 = 370; v = 400 * (-50/1000) + 240 = 220.
  const Eigen::Vector2d px = cam.project({100.0, -50.0, 1000.0});
  EXPECT_NEAR(px.x(), 370.0, 1e-12);
  EXPECT_NEAR(px.y(), 220.0, 1e-12);
}

TEST(CameraModel, RadialDistortionMatchesHandComputation) {
  const CameraModel cam(simple({0.1, 0.0, 0.0, 0.0, 0.0}));
  // x = 0.1, y = 0: r² = 0.01, radial = 1 + 0.1·0.01 = 1.001, x_d = 0.1001 -> u = 370.05.
  const Eigen::Vector2d px = cam.project({100.0, 0.0, 1000.0});
  EXPECT_NEAR(px.x(), 370.05, 1e-12);
  EXPECT_NEAR(px.y(), 240.0, 1e-12);
}

TEST(CameraModel, TangentialAndHigherOrderDistortionMatchHandComputation) {
  const CameraModel cam(simple({0.0, 0.5, 0.01, 0.02, 2.0}));
  // x = 0.1, y = 0.2: r² = 0.05; radial = 1 + 0.5·0.0025 + 2·0.000125 = 1.0015
  // x_d = 0.1·1.0015 + 2·0.01·0.1·0.2 + 0.02·(0.05 + 0.02) = 0.10015 + 0.0004 + 0.0014 = 0.10195
  // y_d = 0.2·1.0015 + 0.01·(0.05 + 0.08) + 2·0.02·0.1·0.2 = 0.2003 + 0.0013 + 0.0008 = 0.2024
  const Eigen::Vector2d d = cam.distort({0.1, 0.2});
  EXPECT_NEAR(d.x(), 0.10195, 1e-14);
  EXPECT_NEAR(d.y(), 0.2024, 1e-14);
}

TEST(CameraModel, BackProjectionInvertsProjectionOverTheKinectImage) {
  const Calibration c = kinect_v1_default_calibration();
  for (const Intrinsics& k : {c.depth, c.color}) {
    const CameraModel cam(k);
    double worst = 0.0;
    for (int v = 0; v < k.height; v += 16) {
      for (int u = 0; u < k.width; u += 16) {
        const Eigen::Vector3d p = cam.back_project(u, v, 900.0);
        EXPECT_DOUBLE_EQ(p.z(), 900.0);
        worst = std::max(worst, (cam.project(p) - Eigen::Vector2d(u, v)).norm());
      }
    }
    // Gauss–Newton converges to machine precision; 1e-9 px is far below anything that matters.
    EXPECT_LT(worst, 1e-9);
  }
}

TEST(CameraModel, RayTableAgreesWithBackProjection) {
  const CameraModel cam(kinect_v1_default_calibration().depth);
  const DepthRayTable table(cam);
  for (const auto& [u, v] : {std::pair{0, 0}, {639, 479}, {320, 240}, {17, 401}}) {
    const Eigen::Vector3d exact = cam.back_project(u, v, 1234.0);
    const Eigen::Vector3f fast = table.point(u, v, 1234.0f);
    EXPECT_LT((exact - fast.cast<double>()).norm(), 1e-3);  // float storage: ~1e-7 relative
  }
}

TEST(CameraModel, DepthToColorWithPureTranslation) {
  Calibration c;
  c.depth = simple();
  c.color = simple();
  c.T_color_depth = Eigen::Matrix4d::Identity();
  c.T_color_depth(0, 3) = -25.0;  // color camera 25 mm towards +x
  const CameraModel d(c.depth), col(c.color);
  Eigen::Vector2d px;
  ASSERT_TRUE(depth_pixel_to_color(c, d, col, 320.0, 240.0, 1000.0, px));
  // p_color = (0,0,1000) + (-25,0,0): u = 500·(-25/1000) + 320 = 307.5.
  EXPECT_NEAR(px.x(), 307.5, 1e-9);
  EXPECT_NEAR(px.y(), 240.0, 1e-9);
}

TEST(Calibration, KinectDefaultIsRigidAndPlacesColorCameraTowardsProjector) {
  const Calibration c = kinect_v1_default_calibration();
  EXPECT_NO_THROW(c.validate("default"));
  const Eigen::Matrix4d T_depth_color = c.T_color_depth.inverse();
  // The color camera centre in depth coordinates: ~20 mm along +x (shared/KINECT.md).
  EXPECT_NEAR(T_depth_color(0, 3), 19.985, 1e-9);
  EXPECT_NEAR(T_depth_color(1, 3), -0.744, 1e-9);
  EXPECT_NEAR(T_depth_color(2, 3), -10.917, 1e-9);
  EXPECT_EQ(c.depth.width, 640);
  EXPECT_DOUBLE_EQ(c.depth.fx, 594.214);
  EXPECT_DOUBLE_EQ(c.color.cy, 267.481);
}

}  // namespace
}  // namespace tb::io
