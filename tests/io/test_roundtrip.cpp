#include <gtest/gtest.h>

#include <fstream>
#include <iomanip>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/frame_truth.hpp"
#include "pipeline/io/frames.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/inspect.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "tests/support/fixture_dataset.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::io {
namespace {

using tb::testing::TempDir;

Eigen::Matrix4d some_rigid() {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(12.5, -3.25, 901.125);
  return T;
}

TEST(RoundTrip, DatasetAndPatientYaml) {
  TempDir tmp;
  DatasetInfo d;
  d.name = "my set";
  d.patients = {"007", "PX_044_001_U"};
  write_dataset_info(tmp.path(), d);
  const DatasetInfo back = read_dataset_info(tmp.path());
  EXPECT_EQ(back.format, kDatasetFormat);
  EXPECT_EQ(back.name, d.name);
  EXPECT_EQ(back.patients, d.patients);  // "007" stays text

  PatientInfo p{"007", "London", 15.0, "kinect_v1", "a \"quoted\" note"};
  write_patient_info(tmp / "patient.yaml", p);
  const PatientInfo pb = read_patient_info(tmp / "patient.yaml");
  EXPECT_EQ(pb.id, "007");
  EXPECT_EQ(pb.site, "London");
  EXPECT_EQ(pb.frame_rate_hz, 15.0);
  EXPECT_EQ(pb.notes, p.notes);
}

TEST(RoundTrip, CalibrationIsExact) {
  TempDir tmp;
  const Calibration c = kinect_v1_default_calibration();
  write_calibration(tmp / "calibration.yaml", c);
  const Calibration b = read_calibration(tmp / "calibration.yaml");
  EXPECT_EQ(b.depth.fx, c.depth.fx);
  EXPECT_EQ(b.color.distortion, c.color.distortion);
  EXPECT_EQ(b.depth.distortion, c.depth.distortion);
  EXPECT_EQ(b.T_color_depth, c.T_color_depth);  // shortest round-trip formatting is exact
  EXPECT_EQ(b.depth_unit_mm, 1.0);
}

TEST(RoundTrip, DepthPngIsLossless) {
  TempDir tmp;
  cv::Mat depth(480, 640, CV_16UC1);
  cv::randu(depth, 0, 65535);
  write_depth_png(tmp / "d.png", depth);
  const cv::Mat back = read_depth_png(tmp / "d.png", cv::Size(640, 480));
  EXPECT_EQ(cv::norm(depth, back, cv::NORM_INF), 0.0);
}

TEST(RoundTrip, ColorPngIsLosslessAndJpegIsClose) {
  TempDir tmp;
  cv::Mat color(48, 64, CV_8UC3, cv::Scalar(30, 120, 210));
  cv::rectangle(color, {10, 10}, {30, 30}, cv::Scalar(200, 60, 10), cv::FILLED);
  write_color_image(tmp / "c.png", color);
  EXPECT_EQ(cv::norm(color, read_color_image(tmp / "c.png"), cv::NORM_INF), 0.0);
  // JPEG is lossy: on a smooth, skin-like gradient (what the frames mostly hold) quality 95 stays
  // within about one grey level RMS, i.e. PSNR well above 40 dB; 38 dB leaves margin.
  cv::Mat smooth(480, 640, CV_8UC3);
  for (int v = 0; v < smooth.rows; ++v) {
    for (int u = 0; u < smooth.cols; ++u) {
      smooth.at<cv::Vec3b>(v, u) =
          cv::Vec3b(static_cast<uchar>(120 + u / 8), static_cast<uchar>(140 + v / 8), 200);
    }
  }
  write_color_image(tmp / "c.jpg", smooth, 95);
  const cv::Mat jpg = read_color_image(tmp / "c.jpg", cv::Size(640, 480));
  EXPECT_GT(cv::PSNR(smooth, jpg), 38.0);
}

TEST(RoundTrip, MaskAndLabels) {
  TempDir tmp;
  cv::Mat mask(480, 640, CV_8UC1, cv::Scalar(0));
  cv::circle(mask, {320, 240}, 100, cv::Scalar(255), cv::FILLED);
  write_mask_png(tmp / "m.png", mask);
  EXPECT_EQ(cv::norm(mask, read_mask_png(tmp / "m.png", cv::Size(640, 480)), cv::NORM_INF), 0.0);
  cv::Mat labels(480, 640, CV_8UC1);
  cv::randu(labels, 0, 9);
  write_label_png(tmp / "l.png", labels);
  EXPECT_EQ(cv::norm(labels, read_label_png(tmp / "l.png"), cv::NORM_INF), 0.0);
}

TEST(RoundTrip, PoseAnnotations) {
  TempDir tmp;
  PoseAnnotations a;
  a.intervals = {FrameInterval{10, 40}, FrameInterval{200, 230}, FrameInterval{400, 433}};
  a.manual = std::array<std::int64_t, 3>{25, 215, 420};
  write_pose_annotations(tmp / "poses.yaml", a);
  const PoseAnnotations b = read_pose_annotations(tmp / "poses.yaml");
  EXPECT_EQ(b.interval(View::Frontal).first, 200);
  EXPECT_EQ(b.interval(View::Right).last, 433);
  ASSERT_TRUE(b.manual.has_value());
  EXPECT_EQ((*b.manual)[static_cast<int>(View::Left)], 25);
  // Leading zeros are allowed in ids and compared as integers.
  std::ofstream(tmp / "zeros.yaml") << "intervals: {left: [0010, 0040], frontal: [0200, 0230], "
                                       "right: [0400, 0433]}\n";
  EXPECT_EQ(read_pose_annotations(tmp / "zeros.yaml").interval(View::Left).first, 10);
}

TEST(Transform, Float32RoundedRotationsAreRigidAndAShearIsNot) {
  tb::testing::TempDir tmp;
  const Eigen::Matrix4d T = some_rigid();
  auto write = [&](const Eigen::Matrix4d& M, int digits) {
    std::ofstream out(tmp / "T.txt");
    out << std::setprecision(digits);
    for (int r = 0; r < 4; ++r)
      out << M(r, 0) << ' ' << M(r, 1) << ' ' << M(r, 2) << ' ' << M(r, 3) << '\n';
  };
  // Every entry rounded to float32, as a recorder that keeps float poses writes them.
  write(T.cast<float>().cast<double>(), 9);
  EXPECT_NO_THROW(read_transform_txt(tmp / "T.txt"));
  // A pose tracked in float32: 300 small steps composed in single precision drift from
  // orthonormal by more than the old 1e-6 bound.
  Eigen::Matrix3f R = Eigen::Matrix3f::Identity();
  const Eigen::Matrix3f step =
      Eigen::AngleAxisf(0.003f, Eigen::Vector3f(1, 2, 3).normalized()).toRotationMatrix();
  for (int i = 0; i < 300; ++i) R = (R * step).eval();
  Eigen::Matrix4d tracked = T;
  tracked.topLeftCorner<3, 3>() = R.cast<double>();
  const Eigen::Matrix3d Rd = R.cast<double>();
  const double drift = (Rd.transpose() * Rd - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  EXPECT_GT(drift, 1e-6);
  EXPECT_LT(drift, kRigidTolerance / 10);
  write(tracked, 9);
  EXPECT_NO_THROW(read_transform_txt(tmp / "T.txt"));
  // Printed with 6 significant digits.
  write(T, 6);
  EXPECT_NO_THROW(read_transform_txt(tmp / "T.txt"));
  // A 0.1 % shear is no rotation.
  Eigen::Matrix4d S = T;
  S(0, 1) += 1e-3;
  write(S, 17);
  EXPECT_THROW(read_transform_txt(tmp / "T.txt"), DatasetError);
}

TEST(RoundTrip, TransformTxt) {
  TempDir tmp;
  write_transform_txt(tmp / "T.txt", some_rigid());
  EXPECT_EQ(read_transform_txt(tmp / "T.txt"), some_rigid());
}

TEST(RoundTrip, FrameTruthCsv) {
  TempDir tmp;
  std::vector<FrameTruth> rows = {{0, -88.5, 0.0, some_rigid()},
                                  {3, 12.25, 1.5, Eigen::Matrix4d::Identity()}};
  write_frame_truth(tmp / "frames.csv", rows);
  const auto back = read_frame_truth(tmp / "frames.csv");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[1].frame_id, 3);
  EXPECT_EQ(back[0].yaw_deg, -88.5);
  EXPECT_EQ(back[0].T_camera_body, some_rigid());
}

Mesh small_mesh() {
  Mesh m;
  m.vertices = {{0, 0, 0}, {1.5f, 0, 0}, {0, 2.25f, 0}, {0, 0, -3.125f}};
  m.faces = {{0, 1, 2}, {0, 2, 3}};
  m.normals = {{0, 0, 1}, {0, 0, 1}, {1, 0, 0}, {0, 1, 0}};
  m.colors = {{{255, 0, 0}}, {{0, 255, 0}}, {{0, 0, 255}}, {{7, 8, 9}}};
  m.scalars = {{"distance", {0.5f, 1.0f, 1.5f, 2.0f}}};
  return m;
}

void expect_same(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  for (std::size_t i = 0; i < a.vertices.size(); ++i) EXPECT_EQ(a.vertices[i], b.vertices[i]);
  ASSERT_EQ(a.faces.size(), b.faces.size());
  for (std::size_t i = 0; i < a.faces.size(); ++i) EXPECT_EQ(a.faces[i], b.faces[i]);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.colors, b.colors);
  ASSERT_EQ(a.scalars.size(), b.scalars.size());
  for (std::size_t i = 0; i < a.scalars.size(); ++i) {
    EXPECT_EQ(a.scalars[i].name, b.scalars[i].name);
    EXPECT_EQ(a.scalars[i].values, b.scalars[i].values);
  }
}

TEST(RoundTrip, PlyBinaryAndAsciiMeshAndCloud) {
  TempDir tmp;
  const Mesh m = small_mesh();
  write_ply(tmp / "b.ply", m, PlyFormat::BinaryLittleEndian);
  expect_same(m, read_ply(tmp / "b.ply"));
  write_ply(tmp / "a.ply", m, PlyFormat::Ascii);
  expect_same(m, read_ply(tmp / "a.ply"));
  Mesh cloud = m;
  cloud.faces.clear();
  write_ply(tmp / "c.ply", cloud);
  const Mesh back = read_ply(tmp / "c.ply");
  EXPECT_TRUE(back.is_cloud());
  expect_same(cloud, back);
}

TEST(RoundTrip, PlyAsciiListsOfWideTypesWithShortValuesRead) {
  // An ASCII list of doubles written "0 0 0 ..." takes two characters an entry, not eight bytes:
  // its count must be bounded by the text that is left, not by the binary size.
  TempDir tmp;
  std::ofstream(tmp / "l.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                  "property float y\nproperty float z\n"
                                  "property list uchar double extra\nend_header\n"
                                  "0 0 0 10 0 0 0 0 0 0 0 0 0 0\n1 0 0 0\n0 1 0 0\n";
  const Mesh m = read_ply(tmp / "l.ply");
  EXPECT_EQ(m.vertices.size(), 3u);
}

TEST(RoundTrip, PlyBigEndianDoublesAndQuads) {
  TempDir tmp;
  // A hand-written big-endian file: two double vertices... and a quad over four vertices.
  std::string body =
      "ply\nformat binary_big_endian 1.0\nelement vertex 4\nproperty double x\n"
      "property double y\nproperty double z\nelement face 1\n"
      "property list uchar uint vertex_index\nend_header\n";
  auto put_be = [&body](const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    for (std::size_t i = 0; i < n; ++i) body += c[n - 1 - i];
  };
  const double coords[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0.5}};
  for (const auto& v : coords) {
    for (const double c : v) put_be(&c, 8);
  }
  body += static_cast<char>(4);
  for (const std::uint32_t i : {0u, 1u, 2u, 3u}) put_be(&i, 4);
  std::ofstream(tmp / "be.ply", std::ios::binary) << body;
  const Mesh m = read_ply(tmp / "be.ply");
  ASSERT_EQ(m.vertices.size(), 4u);
  EXPECT_FLOAT_EQ(m.vertices[3].z(), 0.5f);
  ASSERT_EQ(m.faces.size(), 2u);  // fan-triangulated quad
  EXPECT_EQ(m.faces[1], Eigen::Vector3i(0, 2, 3));
}

TEST(RoundTrip, FixtureDatasetInspectsClean) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp.path(), {2, 12, true, 3, 1.5});
  const DatasetInspection r = inspect_dataset(tmp.path());
  for (const auto& p : r.patients) {
    for (const auto& problem : p.problems) ADD_FAILURE() << problem.to_string();
  }
  ASSERT_EQ(r.patients.size(), 2u);
  const PatientInspection& p = r.patients[0];
  EXPECT_EQ(p.depth.frames, 12u);
  EXPECT_EQ(p.color.frames, 12u);
  EXPECT_DOUBLE_EQ(p.depth.span_s(), 0.737);
  EXPECT_NEAR(p.depth.mean_rate_hz(), 1000.0 / 67.0, 1e-9);
  EXPECT_TRUE(p.has_poses);
  EXPECT_TRUE(p.has_manual_picks);
  EXPECT_EQ(p.masks.size(), 4u);
  EXPECT_EQ(p.reference_points, 41u * 80u);
  EXPECT_EQ(p.reference_triangles, 2u * 40u * 80u);
  EXPECT_EQ(p.label_images, 12u);
}

TEST(RoundTrip, PatientReadsFramesOnDemand) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp.path(), {1, 6, false, 4, 0.0});
  const Patient p = Patient::open(tmp.path(), "P001");
  ASSERT_EQ(p.depth_frames().size(), 6u);
  EXPECT_EQ(p.depth_frames()[2].id_text, "002");
  EXPECT_EQ(p.depth_index(2), std::optional<std::size_t>(2));
  EXPECT_FALSE(p.depth_index(99).has_value());
  const cv::Mat d = p.read_depth(3);
  EXPECT_EQ(d.type(), CV_16UC1);
  // Noise-free fixture: the ray through the principal point hits the wall or the ellipsoid front.
  const auto centre = d.at<std::uint16_t>(243, 339);
  EXPECT_GT(centre, 800);
  EXPECT_LT(centre, 2300);
  EXPECT_EQ(p.read_color(0).type(), CV_8UC3);
  EXPECT_EQ(p.read_mask("rPC_F").size(), cv::Size(640, 480));
}

}  // namespace
}  // namespace tb::io
