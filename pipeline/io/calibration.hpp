#pragma once

#include <Eigen/Geometry>
#include <filesystem>

#include "pipeline/io/camera_model.hpp"

namespace tb::io {

// calibration.yaml of a patient: both cameras, the rigid map from depth to color camera
// coordinates (mm), and the depth unit (mm per PNG count).
struct Calibration {
  Intrinsics depth;
  Intrinsics color;
  Eigen::Matrix4d T_color_depth = Eigen::Matrix4d::Identity();
  double depth_unit_mm = 1.0;

  // Throws DatasetError naming `file` when a value is impossible (size, focal length, unit,
  // non-rigid transform).
  void validate(const std::filesystem::path& file) const;
};

// The widely used Kinect v1 calibration of N. Burrus (shared/KINECT.md).
// Burrus publishes (R, T) with T = (19.985, -0.744, -10.917) mm. We read that pair as the pose of
// the color camera in the depth camera's frame (T_depth_color): the color camera then sits ~20 mm
// towards +x, between the IR camera and the projector (+75 mm along x), as on the device.
// T_color_depth is its inverse.
Calibration kinect_v1_default_calibration();

Calibration read_calibration(const std::filesystem::path& file);
void write_calibration(const std::filesystem::path& file, const Calibration& calibration);

// Maps one depth pixel with depth z (mm) into the color image through T_color_depth.
// Returns false when the point is behind the color camera.
bool depth_pixel_to_color(const Calibration& calibration, const CameraModel& depth_camera,
                          const CameraModel& color_camera, double u, double v, double z_mm,
                          Eigen::Vector2d& color_px);

}  // namespace tb::io
