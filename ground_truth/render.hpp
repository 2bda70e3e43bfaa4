#pragma once

// Z-buffer rasterisation of the phantom through a camera model (with its lens distortion), and
// the analytic background planes (wall, floor) of the scene.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "ground_truth/phantom.hpp"
#include "ground_truth/rng.hpp"
#include "pipeline/io/camera_model.hpp"

namespace tb::gt {

// What a camera sees, noise-free, per pixel (row-major). z = 0 where nothing is seen.
struct RenderOutput {
  int width = 0;
  int height = 0;
  std::vector<float> z;                             // depth along the optical axis, mm
  std::vector<Eigen::Vector3f> normal;              // unit surface normal, camera frame
  std::vector<std::uint8_t> label;                  // BodyPart (0 for wall, floor, nothing)
  std::vector<std::array<std::uint8_t, 3>> albedo;  // sRGB

  // The box rasterize() has drawn into since reset_to(); empty (dirty_u1 < dirty_u0) as set, so
  // that drawing only ever widens it by min and max.
  int dirty_u0 = std::numeric_limits<int>::max(), dirty_v0 = std::numeric_limits<int>::max();
  int dirty_u1 = -1, dirty_v1 = -1;

  void reset(int w, int h);
  // Makes this equal to `base` (the room, for each frame): all of it the first time, and then
  // only the box that rasterize() drew into since — as long as nothing else writes into this
  // and `base` does not change.
  void reset_to(const RenderOutput& base);
  std::size_t index(int u, int v) const { return static_cast<std::size_t>(v) * width + u; }

 private:
  void mark_clean();
  const RenderOutput* base_ = nullptr;  // what reset_to() last copied
};

// Rasterises `mesh` (body frame) seen through `camera` placed by T_camera_body. Depth is
// interpolated perspective-correctly (1/z linear in the image), exact for planar triangles
// under a pinhole; triangles whose three vertex normals face away are culled. With
// `attributes` false only z is written.
void rasterize(const BodyMesh& mesh, const Eigen::Matrix4d& T_camera_body,
               const io::CameraModel& camera, RenderOutput& out, bool attributes = true);

// A piece of furniture beside the patient: an axis-aligned box in the world frame (mm).
struct SideObject {
  Eigen::Vector3d min_corner = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_corner = Eigen::Vector3d::Zero();
  double rgb[3] = {150, 120, 90};
};

// The room: a light-blue wall behind the patient and the floor (world frame: the body frame at
// rest; y up, the patient facing +z towards the camera at yaw 0), and what stands in it.
struct SceneParams {
  double camera_height_mm = 1250.0;   // optical centre above the floor
  double camera_distance_mm = 900.0;  // from the rotation axis
  double camera_pitch_deg = 0.0;      // positive: looking down
  double camera_roll_deg = 0.0;
  double wall_distance_mm = 2100.0;  // behind the rotation axis (1.8–2.5 m)
  double wall_rgb[3] = {168, 200, 228};
  double floor_rgb[3] = {128, 122, 116};
  Eigen::Vector3d light_dir_world =
      Eigen::Vector3d(-0.35, 0.55, 0.76).normalized();  // towards the light
  double ambient = 0.42;
  std::vector<SideObject> objects;  // none in the thesis-like presets
};

SceneParams sample_scene(Rng& rng, double patient_height_mm);

// Pose of the depth camera in the world frame.
Eigen::Matrix4d T_world_depth_camera(const SceneParams& scene);

// Fills pixels that see the wall, the floor or a side object nearer than what `out` holds (or where
// it is empty), analytically per pixel ray.
void add_background(const SceneParams& scene, const Eigen::Matrix4d& T_camera_world,
                    const io::DepthRayTable& rays, RenderOutput& out);

}  // namespace tb::gt
