#include "tests/support/fixture_dataset.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/frames.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"

namespace tb::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Eigen::Vector3d kRadii(170.0, 250.0, 110.0);  // ellipsoid half-axes (mm), body frame
constexpr double kWallMm = 2200.0;

// Kinect v1 depth comes from disparity in 1/8 px steps (baseline 75 mm, focal ~580 px;
// shared/KINECT.md), so depth values sit on a grid whose step grows as z².
double kinect_quantise(double z_mm) {
  constexpr double kBf = 75.0 * 580.0;  // mm·px
  const double eighths = std::round(8.0 * kBf / z_mm);
  return 8.0 * kBf / eighths;
}

Eigen::Matrix4d body_pose(double yaw_deg) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(yaw_deg * kPi / 180.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.0, 0.0, 1000.0);
  return T;
}

// Depth along z of the ray (x, y, 1) hitting the ellipsoid at pose T, or 0.
double ray_ellipsoid(const Eigen::Vector2f& ray, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d c = T.topRightCorner<3, 1>();
  const Eigen::Vector3d d = R.transpose() * Eigen::Vector3d(ray.x(), ray.y(), 1.0);
  const Eigen::Vector3d o = R.transpose() * (-c);
  const Eigen::Vector3d ds = d.cwiseQuotient(kRadii), os = o.cwiseQuotient(kRadii);
  const double a = ds.squaredNorm(), b = 2 * ds.dot(os), cc = os.squaredNorm() - 1.0;
  const double disc = b * b - 4 * a * cc;
  if (disc < 0) return 0.0;
  const double t = (-b - std::sqrt(disc)) / (2 * a);
  return t > 0 ? t : 0.0;  // the ray's z component is 1, so t is the depth
}

io::Mesh ellipsoid_mesh(int rings, int segments) {
  io::Mesh m;
  for (int i = 0; i <= rings; ++i) {
    const double th = kPi * i / rings;
    for (int j = 0; j < segments; ++j) {
      const double ph = 2 * kPi * j / segments;
      m.vertices.emplace_back(static_cast<float>(kRadii.x() * std::sin(th) * std::cos(ph)),
                              static_cast<float>(kRadii.y() * std::cos(th)),
                              static_cast<float>(kRadii.z() * std::sin(th) * std::sin(ph)));
    }
  }
  for (int i = 0; i < rings; ++i) {
    for (int j = 0; j < segments; ++j) {
      const int a = i * segments + j, b = i * segments + (j + 1) % segments;
      const int c = a + segments, d = b + segments;
      m.faces.emplace_back(a, c, b);
      m.faces.emplace_back(b, c, d);
    }
  }
  return m;
}

}  // namespace

void write_fixture_dataset(const std::filesystem::path& dir, const FixtureOptions& o) {
  std::filesystem::create_directories(dir);
  io::DatasetInfo info;
  info.name = "fixture";
  for (int p = 0; p < o.patients; ++p) info.patients.push_back(fixture_patient_id(p));
  io::write_dataset_info(dir, info);

  const io::Calibration calib = io::kinect_v1_default_calibration();
  const io::CameraModel depth_camera(calib.depth);
  const io::DepthRayTable rays(depth_camera);
  cv::RNG rng(o.seed);

  for (int p = 0; p < o.patients; ++p) {
    const std::string id = fixture_patient_id(p);
    const io::PatientPaths paths(dir / id);
    io::PatientInfo pinfo;
    pinfo.id = id;
    pinfo.site = "fixture";
    io::write_patient_info(paths.patient_yaml, pinfo);
    io::write_calibration(paths.calibration_yaml, calib);

    std::vector<io::FrameTruth> truth;
    cv::Mat frontal_mask;
    const int frontal = o.frames / 2;
    for (int f = 0; f < o.frames; ++f) {
      const double yaw = -90.0 + 180.0 * f / std::max(1, o.frames - 1);
      const Eigen::Matrix4d T = body_pose(yaw);
      cv::Mat depth(calib.depth.height, calib.depth.width, CV_16UC1);
      cv::Mat labels(depth.size(), CV_8UC1, cv::Scalar(0));
      for (int v = 0; v < depth.rows; ++v) {
        for (int u = 0; u < depth.cols; ++u) {
          const Eigen::Vector3f r = rays.point(u, v, 1.0f);
          const double z = ray_ellipsoid(r.head<2>(), T);
          const double value =
              kinect_quantise((z > 0 ? z : kWallMm) + rng.gaussian(o.depth_noise_mm));
          depth.at<std::uint16_t>(v, u) = static_cast<std::uint16_t>(std::lround(value));
          if (z > 0) labels.at<std::uint8_t>(v, u) = 1;
        }
      }
      const std::string id_text = std::to_string(1000 + f).substr(1);  // 000, 001, ...
      const std::int64_t t_depth = 1000 + 67 * f;
      io::write_depth_png(paths.depth_dir / io::frame_file_name(id_text, t_depth, ".png"), depth);
      cv::Mat color(calib.color.height, calib.color.width, CV_8UC3, cv::Scalar(220, 200, 170));
      cv::ellipse(color, {320, 240}, {110, 160}, 0, 0, 360, cv::Scalar(150, 170, 215), cv::FILLED);
      io::write_color_image(paths.color_dir / io::frame_file_name(id_text, t_depth + 12,
                                                                  o.jpeg_color ? ".jpg" : ".png"),
                            color);
      io::write_label_png(paths.label(id_text), labels);
      truth.push_back({f, yaw, 2 * kPi * f / 60.0, T});
      if (f == frontal) frontal_mask = labels * 255;
    }
    io::write_frame_truth(paths.frames_csv, truth);

    io::PoseAnnotations poses;
    const int q = std::max(1, o.frames / 5);
    poses.intervals = {io::FrameInterval{0, q - 1},
                       io::FrameInterval{frontal - q / 2, frontal + q / 2},
                       io::FrameInterval{o.frames - q, o.frames - 1}};
    poses.manual = std::array<std::int64_t, 3>{q / 2, frontal, o.frames - 1 - q / 2};
    io::write_pose_annotations(paths.poses_yaml, poses);
    for (const char* name : io::kMaskNames) io::write_mask_png(paths.mask(name), frontal_mask);

    io::write_ply(paths.reference_ply, ellipsoid_mesh(40, 80));
    io::write_transform_txt(paths.T_frontal_reference_txt,
                            body_pose(truth[static_cast<std::size_t>(frontal)].yaw_deg));
  }
}

}  // namespace tb::testing
