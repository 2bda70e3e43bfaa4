// `import` / `export` of the TUM RGB-D layout: a patient written out and read back is the same
// dataset (frames, depth to the millimetre, calibration, annotations); the calibration kinds
// researchers have (OpenCV FileStorage, ROS camera_info) read; bad input names file and line.
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iomanip>
#include <opencv2/core.hpp>
#include <sstream>

#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/frames.hpp"
#include "pipeline/io/images.hpp"
#include "pipeline/io/inspect.hpp"
#include "pipeline/io/layouts.hpp"
#include "tests/support/fixture_dataset.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::io {
namespace {

namespace fs = std::filesystem;

std::string bytes_of(const fs::path& f) {
  std::ifstream in(f, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const DatasetError& e) {
    return e.what();
  }
  return "no error";
}

TEST(TumLayout, APatientExportedAndImportedIsTheSameDataset) {
  tb::testing::TempDir tmp;
  tb::testing::write_fixture_dataset(tmp / "ds", {1, 12, true, 3, 1.0});
  const std::string id = tb::testing::fixture_patient_id(0);
  export_tum(tmp / "ds", id, tmp / "tum");
  ImportOptions o;
  o.patient = id;
  const ImportSummary s = import_tum(tmp / "tum", tmp / "back", o);
  EXPECT_EQ(s.depth_frames, 12);
  EXPECT_TRUE(s.copied_annotations);
  const PatientPaths a(tmp / "ds" / id), b(tmp / "back" / id);
  const auto da = list_frames(a.depth_dir, {".png"}), db = list_frames(b.depth_dir, {".png"});
  ASSERT_EQ(da.size(), db.size());
  for (std::size_t i = 0; i < da.size(); ++i) {
    EXPECT_EQ(da[i].id, db[i].id);
    EXPECT_EQ(da[i].timestamp_ms, db[i].timestamp_ms);
    // Millimetres written as 5000 counts a metre and read back at 0.2 mm a count: exact.
    const cv::Mat x = read_depth_png(da[i].path), y = read_depth_png(db[i].path);
    EXPECT_EQ(cv::countNonZero(x != y), 0) << da[i].path;
  }
  const auto ca = list_frames(a.color_dir, {".jpg", ".png"});
  const auto cb = list_frames(b.color_dir, {".jpg", ".png"});
  ASSERT_EQ(ca.size(), cb.size());
  for (std::size_t i = 0; i < ca.size(); ++i) {
    EXPECT_EQ(ca[i].timestamp_ms, cb[i].timestamp_ms);
    EXPECT_EQ(bytes_of(ca[i].path), bytes_of(cb[i].path));  // copied, not re-encoded
  }
  const Calibration k1 = read_calibration(a.calibration_yaml),
                    k2 = read_calibration(b.calibration_yaml);
  EXPECT_EQ(k1.depth.fx, k2.depth.fx);
  EXPECT_EQ(k1.color.cx, k2.color.cx);
  EXPECT_TRUE(k1.T_color_depth.isApprox(k2.T_color_depth, 1e-12));
  EXPECT_EQ(bytes_of(a.poses_yaml), bytes_of(b.poses_yaml));
  EXPECT_TRUE(inspect_patient(tmp / "back", id).problems.empty());
  EXPECT_EQ(read_dataset_info(tmp / "back").patients, std::vector<std::string>{id});

  // Mirrored images are flipped back: the imported depth is the exported one mirrored.
  o.patient = "MIRRORED";
  o.mirrored = true;
  import_tum(tmp / "tum", tmp / "back", o);
  const cv::Mat m = read_depth_png(
      list_frames(PatientPaths(tmp / "back" / "MIRRORED").depth_dir, {".png"})[3].path);
  cv::Mat flipped;
  cv::flip(read_depth_png(da[3].path), flipped, 1);
  EXPECT_EQ(cv::countNonZero(m != flipped), 0);
  EXPECT_EQ(read_dataset_info(tmp / "back").patients.size(), 2u);  // added to the dataset
  // An existing patient is not overwritten.
  EXPECT_NE(error_of([&] { import_tum(tmp / "tum", tmp / "back", o); }).find("already exists"),
            std::string::npos);
}

TEST(TumLayout, BadListsAndMissingFilesNameTheFileAndLine) {
  tb::testing::TempDir tmp;
  tb::testing::write_fixture_dataset(tmp / "ds", {1, 4, true, 3, 1.0});
  export_tum(tmp / "ds", tb::testing::fixture_patient_id(0), tmp / "tum");
  ImportOptions o;
  o.patient = "X";
  {
    std::ofstream(tmp / "tum" / "depth.txt", std::ios::app) << "0.9 depth/a.png extra\n";
    const std::string e = error_of([&] { import_tum(tmp / "tum", tmp / "out", o); });
    EXPECT_NE(e.find("depth.txt: line 8: expected '<timestamp in s> <file>'"), std::string::npos)
        << e;
  }
  {
    std::ofstream(tmp / "tum" / "depth.txt") << "# one frame\n0.5 depth/missing.png\n";
    const std::string e = error_of([&] { import_tum(tmp / "tum", tmp / "out2", o); });
    EXPECT_NE(e.find("missing.png"), std::string::npos) << e;
    EXPECT_FALSE(fs::exists(tmp / "out2" / "X"));  // nothing half-written is left
  }
  fs::remove(tmp / "tum" / "rgb.txt");
  EXPECT_NE(error_of([&] { import_tum(tmp / "tum", tmp / "out3", o); }).find("rgb.txt: missing"),
            std::string::npos);
}

TEST(Calibrations, OpenCvAndRosFilesReadAsARegisteredPair) {
  tb::testing::TempDir tmp;
  {
    cv::FileStorage f((tmp / "cam.yaml").string(), cv::FileStorage::WRITE);
    f << "image_width" << 640 << "image_height" << 480;
    f << "camera_matrix" << (cv::Mat_<double>(3, 3) << 525, 0, 319.5, 0, 526, 239.5, 0, 0, 1);
    f << "distortion_coefficients" << (cv::Mat_<double>(1, 5) << 0.1, -0.2, 0.001, 0.002, 0.05);
  }
  const Calibration c = read_any_calibration(tmp / "cam.yaml");
  EXPECT_EQ(c.depth.fx, 525.0);
  EXPECT_EQ(c.color.fy, 526.0);
  EXPECT_EQ(c.depth.cy, 239.5);
  EXPECT_EQ(c.color.distortion[4], 0.05);
  EXPECT_EQ(c.depth.width, 640);
  EXPECT_TRUE(c.T_color_depth.isIdentity());
  std::ofstream(tmp / "ros.yaml")
      << "image_width: 640\nimage_height: 480\ncamera_name: rgb\n"
         "camera_matrix: {rows: 3, cols: 3, data: [517.3, 0, 318.6, 0, 516.5, 255.3, 0, 0, 1]}\n"
         "distortion_model: plumb_bob\n"
         "distortion_coefficients: {rows: 1, cols: 5, data: [0.2624, -0.9531, -0.0054, 0.0026, "
         "1.1633]}\n";
  const Calibration r = read_any_calibration(tmp / "ros.yaml");
  EXPECT_EQ(r.depth.fx, 517.3);
  EXPECT_EQ(r.color.cx, 318.6);
  EXPECT_EQ(r.depth.distortion[1], -0.9531);
  std::ofstream(tmp / "other.yaml") << "focal: 500\n";
  const std::string e = error_of([&] { read_any_calibration(tmp / "other.yaml"); });
  EXPECT_NE(e.find("other.yaml: not a calibration torsobench knows"), std::string::npos) << e;
  std::ofstream(tmp / "bad.yaml")
      << "image_width: 640\nimage_height: 480\ncamera_matrix: {data: [1, 2]}\n";
  EXPECT_NE(error_of([&] { read_any_calibration(tmp / "bad.yaml"); }).find("9 numbers"),
            std::string::npos);
}

TEST(ReferenceScans, ObjAndStlInOtherUnitsAndAxesReadAsThePlyTheyCameFrom) {
  // A tetrahedron in millimetres; written in metres with its y and z swapped (y up, as scanners
  // write), as OBJ (a quad fanned into two triangles, v/vt/vn corners), binary and ASCII STL.
  tb::testing::TempDir tmp;
  const std::vector<Eigen::Vector3f> v = {{0, 0, 900}, {100, 0, 900}, {0, 150, 920}, {0, 0, 1000}};
  const auto metres_y_up = [](const Eigen::Vector3f& p) {  // (x, y, z) mm -> (x, z, -y) m
    return Eigen::Vector3f(p.x() / 1000, p.z() / 1000, -p.y() / 1000);
  };
  {
    std::ofstream o(tmp / "scan.obj");
    o << "# a scan\nmtllib skin.mtl\n";
    for (const auto& p : v) {
      const Eigen::Vector3f q = metres_y_up(p);
      o << "v " << std::setprecision(9) << q.x() << " " << q.y() << " " << q.z() << "\n";
    }
    o << "vt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1 4/1/1\nf -1 -2 -3\n";
  }
  // Back from (x, z, -y) in metres: torsobench's x = x, y = -z, z = y.
  ReferenceImport o;
  o.unit_mm = 1000.0;
  o.axes = "x,-z,y";
  const Mesh obj = read_reference_scan(tmp / "scan.obj", o);
  ASSERT_EQ(obj.vertices.size(), 4u);
  ASSERT_EQ(obj.faces.size(), 3u);  // the quad's two triangles and the last one
  for (std::size_t i = 0; i < v.size(); ++i)
    EXPECT_LT((obj.vertices[i] - v[i]).norm(), 1e-3f) << i;  // float metres: ~1e-4 mm
  EXPECT_EQ(obj.faces[1], Eigen::Vector3i(0, 2, 3));
  EXPECT_EQ(obj.faces[2], Eigen::Vector3i(3, 2, 1));
  // STL repeats each triangle's corners: they merge back into the 4 vertices.
  const std::vector<Eigen::Vector3i> tris = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  {
    std::ofstream b(tmp / "scan.stl", std::ios::binary);
    b << std::string(80, ' ');
    const std::uint32_t n = 4;
    b.write(reinterpret_cast<const char*>(&n), 4);
    for (const auto& t : tris) {
      const float normal[3] = {0, 0, 0};
      b.write(reinterpret_cast<const char*>(normal), 12);
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3f q = metres_y_up(v[static_cast<std::size_t>(t[c])]);
        b.write(reinterpret_cast<const char*>(q.data()), 12);
      }
      b.write("\0\0", 2);
    }
    std::ofstream a(tmp / "ascii.stl");
    a << "solid scan\n";
    for (const auto& t : tris) {
      a << "facet normal 0 0 0\nouter loop\n";
      for (int c = 0; c < 3; ++c) {
        const Eigen::Vector3f q = metres_y_up(v[static_cast<std::size_t>(t[c])]);
        a << "vertex " << std::setprecision(9) << q.x() << " " << q.y() << " " << q.z() << "\n";
      }
      a << "endloop\nendfacet\n";
    }
    a << "endsolid scan\n";
  }
  for (const char* name : {"scan.stl", "ascii.stl"}) {
    const Mesh stl = read_reference_scan(tmp / name, o);
    ASSERT_EQ(stl.vertices.size(), 4u) << name;
    ASSERT_EQ(stl.faces.size(), 4u) << name;
    for (std::size_t i = 0; i < v.size(); ++i) EXPECT_LT((stl.vertices[i] - v[i]).norm(), 1e-3f);
  }
  // Bad input names the file, and the line for OBJ.
  std::ofstream(tmp / "bad.obj") << "v 0 0 0\nv 1 0 0\nf 1 2 7\n";
  std::string e = error_of([&] { read_reference_scan(tmp / "bad.obj"); });
  EXPECT_NE(e.find("bad.obj: line 3: a face refers to vertex 7"), std::string::npos) << e;
  o.axes = "x,x,z";
  e = error_of([&] { read_reference_scan(tmp / "scan.obj", o); });
  EXPECT_NE(e.find("--reference-axes 'x,x,z'"), std::string::npos) << e;
  e = error_of([&] { read_reference_scan(tmp / "scan.off"); });
  EXPECT_NE(e.find("is not an OBJ, STL or PLY file"), std::string::npos) << e;
}

// Burrus's fit, worked by hand: 1 / (-0.0030711016 * 759 + 3.3309495161) = 1 / 0.99998 m.
TEST(OpenNiLayout, KinectDisparityFollowsBurrussFit) {
  EXPECT_NEAR(kinect_disparity_to_mm(759), 1000.0 / (3.3309495161 - 0.0030711016 * 759), 1e-9);
  EXPECT_NEAR(kinect_disparity_to_mm(759), 1000.02, 0.01);
  EXPECT_NEAR(kinect_disparity_to_mm(500), 556.98, 0.01);  // 1 / 1.79540 m
  EXPECT_EQ(kinect_disparity_to_mm(2047), 0.0);            // the sensor's "no data"
  EXPECT_EQ(kinect_disparity_to_mm(0), 0.0);
  EXPECT_EQ(kinect_disparity_to_mm(1084), 0.0);  // beyond the fit's pole (z < 0 at 1085)
  EXPECT_EQ(kinect_mm_to_disparity(1000.0), 759);
  EXPECT_EQ(kinect_mm_to_disparity(0.0), 2047);
  for (int d = 400; d <= 1070; ++d)  // every disparity a body at 0.5-5 m gives comes back
    EXPECT_EQ(kinect_mm_to_disparity(kinect_disparity_to_mm(d)), d) << d;
}

// Export then import in each depth encoding: ids, timestamps and colour exact; depth exact in
// millimetres and float metres, within half a disparity step (+ the millimetre's rounding) as
// raw disparity.
TEST(OpenNiLayout, EachDepthEncodingRoundTripsASyntheticPatient) {
  tb::testing::TempDir tmp;
  tb::testing::write_fixture_dataset(tmp / "ds", {1, 6, true, 5, 1.0});
  const std::string id = tb::testing::fixture_patient_id(0);
  const PatientPaths a(tmp / "ds" / id);
  const auto da = list_frames(a.depth_dir, {".png"});
  const auto ca = list_frames(a.color_dir, {".jpg", ".png"});
  for (const DepthEncoding e :
       {DepthEncoding::Counts, DepthEncoding::KinectDisparity, DepthEncoding::FloatMetres}) {
    SCOPED_TRACE(to_string(e));
    const fs::path dump = tmp / (std::string("dump_") + to_string(e));
    export_openni(tmp / "ds", id, dump, e);
    ImportOptions o;
    o.patient = id;
    o.depth_encoding = e;
    const fs::path back = tmp / (std::string("back_") + to_string(e));
    const ImportSummary s = import_openni(dump, back, o);
    EXPECT_EQ(s.depth_frames, 6);
    EXPECT_TRUE(s.copied_annotations);
    EXPECT_TRUE(inspect_patient(back, id).problems.empty());
    const PatientPaths b(back / id);
    const auto db = list_frames(b.depth_dir, {".png"});
    ASSERT_EQ(da.size(), db.size());
    int valid = 0;
    for (std::size_t i = 0; i < da.size(); ++i) {
      EXPECT_EQ(da[i].id_text, db[i].id_text);
      EXPECT_EQ(da[i].timestamp_ms, db[i].timestamp_ms);
      const cv::Mat x = read_depth_png(da[i].path), y = read_depth_png(db[i].path);
      if (e != DepthEncoding::KinectDisparity) {
        EXPECT_EQ(cv::countNonZero(x != y), 0) << da[i].path;
        continue;
      }
      for (int r = 0; r < x.rows; ++r) {
        for (int c = 0; c < x.cols; ++c) {
          const double z = x.at<std::uint16_t>(r, c), z2 = y.at<std::uint16_t>(r, c);
          ASSERT_EQ(z == 0.0, z2 == 0.0) << r << " " << c;
          if (z == 0.0) continue;
          ++valid;
          // A disparity step is dz = 0.0030711016 z^2 (z in m); half of it, and 0.5 mm.
          const double half_step_mm = 0.5 * 0.0030711016 * (z / 1e3) * (z / 1e3) * 1e3;
          ASSERT_LE(std::abs(z2 - z), half_step_mm * 1.01 + 0.5) << z << " at " << r << " " << c;
        }
      }
    }
    if (e == DepthEncoding::KinectDisparity) {
      EXPECT_GT(valid, 1000);
    }
    const auto cb = list_frames(b.color_dir, {".jpg", ".png"});
    ASSERT_EQ(ca.size(), cb.size());
    for (std::size_t i = 0; i < ca.size(); ++i)
      EXPECT_EQ(bytes_of(ca[i].path), bytes_of(cb[i].path));
    EXPECT_EQ(bytes_of(a.poses_yaml), bytes_of(b.poses_yaml));
  }
}

TEST(OpenNiLayout, SubfoldersEpochTimesAndBadDumpsNameTheFile) {
  tb::testing::TempDir tmp;
  tb::testing::write_fixture_dataset(tmp / "ds", {1, 3, true, 5, 1.0});
  const std::string id = tb::testing::fixture_patient_id(0);
  const PatientPaths a(tmp / "ds" / id);
  // depth/ and rgb/ sub-folders, names without the prefix, epoch milliseconds.
  fs::create_directories(tmp / "sub" / "depth");
  fs::create_directories(tmp / "sub" / "rgb");
  const std::int64_t epoch = 1700000000000;
  for (const auto& f : list_frames(a.depth_dir, {".png"}))
    fs::copy_file(f.path, tmp / "sub" / "depth" /
                              (f.id_text + "-" + std::to_string(epoch + f.timestamp_ms) + ".png"));
  for (const auto& f : list_frames(a.color_dir, {".jpg", ".png"}))
    fs::copy_file(f.path, tmp / "sub" / "rgb" /
                              (f.id_text + "_" + std::to_string(epoch + f.timestamp_ms) +
                               f.path.extension().string()));
  ImportOptions o;
  o.patient = "SUB";
  import_openni(tmp / "sub", tmp / "out", o);
  const auto back = list_frames(PatientPaths(tmp / "out" / "SUB").depth_dir, {".png"});
  const auto orig = list_frames(a.depth_dir, {".png"});
  ASSERT_EQ(back.size(), orig.size());
  // Epoch times count from the whole second before the first frame.
  const std::int64_t origin = (epoch + orig.front().timestamp_ms) / 1000 * 1000;
  for (std::size_t i = 0; i < back.size(); ++i)
    EXPECT_EQ(back[i].timestamp_ms, epoch + orig[i].timestamp_ms - origin);
  EXPECT_TRUE(inspect_patient(tmp / "out", "SUB").problems.empty());

  // Raw disparity above 11 bits is not disparity.
  fs::create_directories(tmp / "bad");
  for (const auto& f : list_frames(a.color_dir, {".jpg", ".png"}))
    fs::copy_file(f.path, tmp / "bad" /
                              ("rgb_" + f.id_text + "_" + std::to_string(f.timestamp_ms) +
                               f.path.extension().string()));
  write_depth_png(tmp / "bad" / "depth_1_0.png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(3000)));
  o.patient = "BAD";
  o.depth_encoding = DepthEncoding::KinectDisparity;
  std::string e = error_of([&] { import_openni(tmp / "bad", tmp / "out", o); });
  EXPECT_NE(e.find("depth_1_0.png: holds 3000 at column 0, row 0: not the Kinect's 11-bit raw "
                   "disparity"),
            std::string::npos)
      << e;
  EXPECT_FALSE(fs::exists(tmp / "out" / "BAD"));
  // Two files of one id.
  write_depth_png(tmp / "bad" / "depth_01_5.png", cv::Mat(480, 640, CV_16UC1, cv::Scalar(700)));
  e = error_of([&] { import_openni(tmp / "bad", tmp / "out", o); });
  EXPECT_NE(e.find("has the same depth frame id as"), std::string::npos) << e;
  // Float metres asked for, but the dump holds PNGs only.
  o.depth_encoding = DepthEncoding::FloatMetres;
  e = error_of([&] { import_openni(tmp / "bad", tmp / "out", o); });
  EXPECT_NE(e.find("no depth frames: the OpenNI dump layout names them depth_<id>_<ms>.tiff"),
            std::string::npos)
      << e;
}

}  // namespace
}  // namespace tb::io
