#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <vector>

namespace tb::io {

// One row of ground_truth/frames.csv (synthetic data): the true state of the body at a depth
// frame. T_camera_body maps body coordinates (the phantom's own frame, mm) into the depth camera.
struct FrameTruth {
  std::int64_t frame_id = 0;
  double yaw_deg = 0.0;
  double breathing_phase = 0.0;  // radians, 0..2π
  Eigen::Matrix4d T_camera_body = Eigen::Matrix4d::Identity();
};

// Columns: frame_id,yaw_deg,breathing_phase,T00,T01,...,T33 (row-major).
std::vector<FrameTruth> read_frame_truth(const std::filesystem::path& file);
void write_frame_truth(const std::filesystem::path& file, const std::vector<FrameTruth>& rows);

}  // namespace tb::io
