#include "pipeline/io/calibration.hpp"

#include <algorithm>
#include <iomanip>
#include <sstream>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::io {
namespace {

Intrinsics read_intrinsics(const YAML::Node& root, const std::string& name,
                           const std::filesystem::path& file) {
  const YAML::Node node = require_key(root, name, file);
  reject_unknown_keys(node, {"width", "height", "fx", "fy", "cx", "cy", "distortion"}, file, name);
  Intrinsics k;
  k.width = as_int(require_key(node, "width", file, name), name + ".width", file);
  k.height = as_int(require_key(node, "height", file, name), name + ".height", file);
  k.fx = as_finite_double(require_key(node, "fx", file, name), name + ".fx", file);
  k.fy = as_finite_double(require_key(node, "fy", file, name), name + ".fy", file);
  k.cx = as_finite_double(require_key(node, "cx", file, name), name + ".cx", file);
  k.cy = as_finite_double(require_key(node, "cy", file, name), name + ".cy", file);
  if (node["distortion"].IsDefined()) {
    const auto d = as_double_list(node["distortion"], name + ".distortion", file, 5);
    for (std::size_t i = 0; i < 5; ++i) k.distortion[i] = d[i];
  }
  return k;
}

// Plausible ranges (the bound is in every message): an image up to 8192 px a side; focal lengths
// from 0.1 to 100 times the image's larger side (fields of view from ~160 deg down to ~0.6 deg);
// the principal point within the image, give or take its size; distortion coefficients within
// +-100 (a Kinect's are below 2). Beyond them a later stage would index far outside its images.
void validate_intrinsics(const Intrinsics& k, const std::string& name,
                         const std::filesystem::path& file) {
  constexpr int kMaxSide = kMaxImageSide;
  if (k.width <= 0 || k.height <= 0 || k.width > kMaxSide || k.height > kMaxSide) {
    throw DatasetError(file, name + ": image size " + std::to_string(k.width) + "x" +
                                 std::to_string(k.height) + " is outside 1.." +
                                 std::to_string(kMaxSide) + " a side");
  }
  const double side = std::max(k.width, k.height);
  const auto range = [&](const char* key, double v, double lo, double hi, const char* why) {
    if (!(v >= lo && v <= hi)) {
      throw DatasetError(file, name + "." + key + ": " + shortest(v) + " is outside [" +
                                   shortest(lo) + ", " + shortest(hi) + "] (" + why + ")");
    }
  };
  range("fx", k.fx, 0.1 * side, 100.0 * side, "0.1 to 100 times the image's larger side");
  range("fy", k.fy, 0.1 * side, 100.0 * side, "0.1 to 100 times the image's larger side");
  range("cx", k.cx, -k.width, 2.0 * k.width, "the image's width, give or take its width");
  range("cy", k.cy, -k.height, 2.0 * k.height, "the image's height, give or take its height");
  for (std::size_t i = 0; i < k.distortion.size(); ++i) {
    range(("distortion[" + std::to_string(i) + "]").c_str(), k.distortion[i], -100.0, 100.0,
          "k1 k2 p1 p2 k3 of a real lens are far smaller");
  }
}

void emit_intrinsics(std::ostringstream& out, const char* name, const Intrinsics& k) {
  out << name << ":\n"
      << "  width: " << k.width << "\n"
      << "  height: " << k.height << "\n"
      << "  fx: " << shortest(k.fx) << "\n"
      << "  fy: " << shortest(k.fy) << "\n"
      << "  cx: " << shortest(k.cx) << "\n"
      << "  cy: " << shortest(k.cy) << "\n"
      << "  distortion: [" << shortest(k.distortion[0]) << ", " << shortest(k.distortion[1]) << ", "
      << shortest(k.distortion[2]) << ", " << shortest(k.distortion[3]) << ", "
      << shortest(k.distortion[4]) << "]  # k1 k2 p1 p2 k3\n";
}

}  // namespace

void Calibration::validate(const std::filesystem::path& file) const {
  validate_intrinsics(depth, "depth", file);
  validate_intrinsics(color, "color", file);
  // 0.1 um to 10 mm per depth unit: millimetres (1), 0.1 mm (0.1), metres as float would be
  // 1000 per unit and are converted on import instead.
  if (!(depth_unit_mm >= 1e-4 && depth_unit_mm <= 10.0)) {
    throw DatasetError(
        file, "depth_unit_mm: " + shortest(depth_unit_mm) + " is outside [0.0001, 10] mm per unit");
  }
  check_rigid(T_color_depth, file, "T_color_depth");
}

Calibration kinect_v1_default_calibration() {
  Calibration c;
  c.depth = {640,
             480,
             594.214,
             591.041,
             339.308,
             242.739,
             {-0.26386, 0.99967, -7.63e-4, 5.035e-3, -1.30536}};
  c.color = {640,
             480,
             529.215,
             525.564,
             328.943,
             267.481,
             {0.26452, -0.83991, -1.99e-3, 1.44e-3, 0.91192}};
  Eigen::Matrix3d R;
  R << 0.99984629, 0.00126354, -0.01748723,  //
      -0.00147791, 0.99992386, -0.01225138,  //
      0.01747042, 0.01227534, 0.99977202;
  // The published matrix is orthonormal to ~1e-8 only; re-orthonormalise so that it is a
  // rotation to double precision and round-trips exactly.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  R = svd.matrixU() * svd.matrixV().transpose();
  Eigen::Matrix4d T_depth_color = Eigen::Matrix4d::Identity();
  T_depth_color.topLeftCorner<3, 3>() = R;
  T_depth_color.topRightCorner<3, 1>() = Eigen::Vector3d(19.985, -0.744, -10.917);
  c.T_color_depth = T_depth_color.inverse();
  c.depth_unit_mm = 1.0;
  return c;
}

Calibration read_calibration(const std::filesystem::path& file) {
  const YAML::Node root = load_yaml_file(file);
  reject_unknown_keys(root, {"depth", "color", "T_color_depth", "depth_unit_mm"}, file);
  Calibration c;
  c.depth = read_intrinsics(root, "depth", file);
  c.color = read_intrinsics(root, "color", file);
  const YAML::Node t = require_key(root, "T_color_depth", file);
  if (!t.IsSequence() || t.size() != 4) {
    throw DatasetError(file, "'T_color_depth' must be 4 rows of 4 numbers");
  }
  for (int r = 0; r < 4; ++r) {
    const auto row = as_double_list(t[r], "T_color_depth[" + std::to_string(r) + "]", file, 4);
    for (int col = 0; col < 4; ++col) c.T_color_depth(r, col) = row[static_cast<std::size_t>(col)];
  }
  c.depth_unit_mm =
      as_finite_double(require_key(root, "depth_unit_mm", file), "depth_unit_mm", file);
  c.validate(file);
  return c;
}

void write_calibration(const std::filesystem::path& file, const Calibration& c) {
  std::ostringstream out;
  out << "# torsobench calibration (millimetres). T_color_depth maps depth-camera points into\n"
         "# color-camera coordinates: p_color = T_color_depth * p_depth.\n";
  emit_intrinsics(out, "depth", c.depth);
  emit_intrinsics(out, "color", c.color);
  out << "T_color_depth:\n";
  for (int r = 0; r < 4; ++r) {
    out << "  - [" << shortest(c.T_color_depth(r, 0)) << ", " << shortest(c.T_color_depth(r, 1))
        << ", " << shortest(c.T_color_depth(r, 2)) << ", " << shortest(c.T_color_depth(r, 3))
        << "]\n";
  }
  out << "depth_unit_mm: " << shortest(c.depth_unit_mm) << "\n";
  write_text_file(file, out.str());
}

bool depth_pixel_to_color(const Calibration& calibration, const CameraModel& depth_camera,
                          const CameraModel& color_camera, double u, double v, double z_mm,
                          Eigen::Vector2d& color_px) {
  const Eigen::Vector3d p_depth = depth_camera.back_project(u, v, z_mm);
  const Eigen::Vector3d p_color = (calibration.T_color_depth * p_depth.homogeneous()).head<3>();
  if (p_color.z() <= 0.0) return false;
  color_px = color_camera.project(p_color);
  return true;
}

}  // namespace tb::io
