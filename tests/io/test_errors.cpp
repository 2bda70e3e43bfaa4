// Every kind of damage the loaders must recognise: each is reported as one line that names the
// file and the problem, inspection collects it without stopping, and the CLI exits 1 (not a crash).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <functional>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <regex>

#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/inspect.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "tests/support/fixture_dataset.hpp"
#include "tests/support/temp_dir.hpp"

namespace tb::io {
namespace {

namespace fs = std::filesystem;
using tb::testing::TempDir;

struct Damage {
  std::string name;
  std::function<fs::path(const PatientPaths&)> apply;  // returns the file that must be named
  std::string expected;                                // a fragment of the problem text
};

void PrintTo(const Damage& d, std::ostream* os) { *os << d.name; }

fs::path first_file(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir)) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files.at(0);
}

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_all(const fs::path& p, const std::string& s) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
}

void replace_in_file(const fs::path& p, const std::string& from, const std::string& to) {
  std::string s = read_all(p);
  const auto at = s.find(from);
  ASSERT_NE(at, std::string::npos) << from << " not in " << p;
  s.replace(at, from.size(), to);
  write_all(p, s);
}

std::vector<Damage> damages() {
  return {
      {"missing_file",
       [](const PatientPaths& p) {
         fs::remove(p.calibration_yaml);
         return p.calibration_yaml;
       },
       "file is missing"},
      {"missing_folder",
       [](const PatientPaths& p) {
         fs::remove_all(p.color_dir);
         return p.color_dir;
       },
       "folder is missing"},
      {"truncated_image",
       [](const PatientPaths& p) {
         const fs::path f = first_file(p.depth_dir);
         const std::string s = read_all(f);
         write_all(f, s.substr(0, s.size() / 2));
         return f;
       },
       "truncated"},
      {"corrupt_image",
       [](const PatientPaths& p) {
         const fs::path f = first_file(p.color_dir);
         write_all(f, "this is not an image at all");
         return f;
       },
       "not a PNG or JPEG"},
      {"depth_not_16bit",
       [](const PatientPaths& p) {
         const fs::path f = first_file(p.depth_dir);
         cv::imwrite(f.string(), cv::Mat(480, 640, CV_8UC1, cv::Scalar(90)));
         return f;
       },
       "16-bit"},
      {"frame_size",
       [](const PatientPaths& p) {
         const fs::path f = first_file(p.depth_dir);
         cv::imwrite(f.string(), cv::Mat(240, 320, CV_16UC1, cv::Scalar(900)));
         return f;
       },
       "expected 640x480"},
      {"duplicate_id",
       [](const PatientPaths& p) {
         // id 2 like the fixture's "002"; names are scanned sorted, so this one is the second
         const fs::path f = p.depth_dir / "2_99999.png";
         fs::copy_file(first_file(p.depth_dir), f);
         return f;
       },
       "duplicate frame id 2"},
      {"non_numeric_id",
       [](const PatientPaths& p) {
         const fs::path f = p.depth_dir / "00x1_1500.png";
         fs::copy_file(first_file(p.depth_dir), f);
         return f;
       },
       "non-numeric"},
      {"timestamp_backwards",
       [](const PatientPaths& p) {
         const fs::path f = p.depth_dir / "099_5.png";
         fs::copy_file(first_file(p.depth_dir), f);
         return f;
       },
       "timestamp goes backwards"},
      {"malformed_yaml",
       [](const PatientPaths& p) {
         write_all(p.patient_yaml, "id: [P001\nsite: x\n");
         return p.patient_yaml;
       },
       "malformed YAML"},
      {"missing_key",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "  fy:", "  fy_typo:");
         return p.calibration_yaml;
       },
       "unknown key 'depth.fy_typo'"},
      {"missing_required_key",
       [](const PatientPaths& p) {
         replace_in_file(p.patient_yaml, "frame_rate_hz: 15\n", "");
         return p.patient_yaml;
       },
       "missing required key 'frame_rate_hz'"},
      {"non_finite",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "fx: 594.214", "fx: .nan");
         return p.calibration_yaml;
       },
       "not a finite number"},
      // Plausible ranges: each of these once crashed or hung a later stage (issue #19).
      {"principal_point_outside",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "cx: 339.308", "cx: 1e300");
         return p.calibration_yaml;
       },
       "depth.cx: 1e+300 is outside [-640, 1280]"},
      {"focal_length_implausible",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "fx: 594.214", "fx: 1e9");
         return p.calibration_yaml;
       },
       "depth.fx: 1e+09 is outside [64, 64000]"},
      {"depth_unit_huge",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "depth_unit_mm: 1", "depth_unit_mm: 1e300");
         return p.calibration_yaml;
       },
       "depth_unit_mm: 1e+300 is outside [0.0001, 10]"},
      {"depth_unit_tiny",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "depth_unit_mm: 1", "depth_unit_mm: 1e-300");
         return p.calibration_yaml;
       },
       "depth_unit_mm: 1e-300 is outside [0.0001, 10]"},
      {"distortion_implausible",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "distortion: [-0.26386", "distortion: [1e30");
         return p.calibration_yaml;
       },
       "depth.distortion[0]: 1e+30 is outside [-100, 100]"},
      {"image_too_large",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "width: 640", "width: 60000");
         return p.calibration_yaml;
       },
       "image size 60000x480 is outside 1..8192 a side"},
      {"non_rigid",
       [](const PatientPaths& p) {
         Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
         T(0, 0) = 1.001;
         std::ofstream out(p.T_frontal_reference_txt);
         for (int r = 0; r < 4; ++r)
           out << T(r, 0) << ' ' << T(r, 1) << ' ' << T(r, 2) << ' ' << T(r, 3) << '\n';
         return p.T_frontal_reference_txt;
       },
       "not rigid"},
      {"empty_ply",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, "");
         return p.reference_ply;
       },
       "empty"},
      {"malformed_ply",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                   "property float y\nproperty float z\nend_header\n0 0 0\n1 1\n");
         return p.reference_ply;
       },
       "truncated"},
      {"ply_count_beyond_the_file",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\n"
                   "property float x\nproperty float y\nproperty float z\nend_header\n"
                   "0123456789ab");
         return p.reference_ply;
       },
       "declares 4000000000 records, more than the 12 bytes"},
      {"symlink_loop",
       [](const PatientPaths& p) {
         fs::create_symlink("loop_b.png", p.depth_dir / "loop_a.png");
         fs::create_symlink("loop_a.png", p.depth_dir / "loop_b.png");
         return p.depth_dir / "loop_a.png";
       },
       "cannot be read: Too many levels of symbolic links"},
      {"mask_size",
       [](const PatientPaths& p) {
         cv::imwrite(p.mask("rPC_L").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
         return p.mask("rPC_L");
       },
       "expected 640x480"},
  };
}

class DamagedDataset : public ::testing::TestWithParam<Damage> {};

int run_cli(const std::string& args, std::string& output) {
  const std::string cmd = std::string(TORSOBENCH_CLI) + " " + args + " 2>&1";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) return -1;
  char buf[4096];
  while (fgets(buf, sizeof(buf), pipe)) output += buf;
  return pclose(pipe);
}

TEST_P(DamagedDataset, IsReportedInOneLineNamingTheFile) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp.path(), {1, 6, true, 5, 1.0});
  const PatientPaths paths(tmp / "P001");
  const fs::path named = GetParam().apply(paths);

  const DatasetInspection r = inspect_dataset(tmp.path());
  ASSERT_EQ(r.patients.size(), 1u);
  const auto& problems = r.patients[0].problems;
  ASSERT_FALSE(problems.empty()) << GetParam().name << " went unnoticed";
  bool found = false;
  for (const auto& p : problems) {
    if (p.file == named && p.message.find(GetParam().expected) != std::string::npos) found = true;
    EXPECT_EQ(p.to_string().find('\n'), std::string::npos) << "a problem must be one line";
  }
  EXPECT_TRUE(found) << "expected '" << GetParam().expected << "' for " << named << "; got "
                     << problems.front().to_string();

  std::string out;
  const int status = run_cli("inspect --dataset " + tmp.path().string(), out);
  ASSERT_TRUE(WIFEXITED(status)) << "the CLI must exit, not crash";
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;
  EXPECT_NE(out.find("PROBLEM " + named.string() + ": "), std::string::npos) << out;
}

INSTANTIATE_TEST_SUITE_P(EveryKind, DamagedDataset, ::testing::ValuesIn(damages()),
                         [](const auto& case_info) { return case_info.param.name; });

std::vector<std::string> read_lines(const fs::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(StagesOption, EveryCommandReadsTheSameKeysAndNamesABadOne) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp / "ds", {1, 20, true, 9, 1.0});
  const std::string ds = (tmp / "ds").string();
  {
    std::ofstream f(tmp / "good.yaml");
    f << "stages:\n  segmentation: {search_below_top_mm: 300}\n";
    std::ofstream b(tmp / "bad.yaml");
    b << "stages:\n  pose: {lateral_levle: 0.5}\n";
  }
  std::string out;
  int status = run_cli("stages --stages " + (tmp / "good.yaml").string(), out);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << out;
  EXPECT_NE(out.find("segmentation.search_below_top_mm"), std::string::npos) << out;
  EXPECT_NE(out.find("300 "), std::string::npos) << out;
  const std::string bad = (tmp / "bad.yaml").string();
  for (const std::string& cmd :
       {"poses --dataset " + ds + " --out " + (tmp / "p").string(),
        "segment --dataset " + ds + " --out " + (tmp / "s").string(),
        "reconstruct --dataset " + ds + " --patient P001 --out " + (tmp / "r").string(),
        "sweep --dataset " + ds + " --sweep ci --out " + (tmp / "w").string()}) {
    status = run_cli(cmd + " --stages " + bad, out);
    ASSERT_TRUE(WIFEXITED(status)) << cmd << "\n" << out;
    EXPECT_NE(WEXITSTATUS(status), 0) << cmd << "\n" << out;
    EXPECT_NE(out.find(bad), std::string::npos) << cmd << "\n" << out;
    EXPECT_NE(out.find("stages.pose.lateral_levle: unknown key"), std::string::npos) << cmd << "\n"
                                                                                     << out;
  }
}

TEST(PosesCommand, PatientsTooShortToSmoothFailEachInItsRowAndTheSummaryKeepsItsColumns) {
  // The fixture's 20 color frames are one still image, so its 20 depth frames make a single pair
  // (the repeats are dropped): fewer than even the smallest adapted smoothing (sigma 2, 13
  // frames). Both patients get `too_few_frames`, the command still writes every table and exits
  // 1 (a patient failed).
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp / "ds", {2, 20, true, 9, 1.0});
  std::string out;
  const int status =
      run_cli("poses --dataset " + (tmp / "ds").string() + " --out " + (tmp / "out").string(), out);
  ASSERT_TRUE(WIFEXITED(status)) << out;
  EXPECT_EQ(WEXITSTATUS(status), 1) << out;

  const auto selection = read_lines(tmp / "out" / "pose_selection.csv");
  ASSERT_GE(selection.size(), 3u) << out;
  for (const int i : {1, 2})
    EXPECT_NE(selection[static_cast<std::size_t>(i)].find(",too_few_frames,"), std::string::npos)
        << selection[static_cast<std::size_t>(i)];

  // The names the issue fixed, then the added interval; 0 of 2 hits: Wilson's [0, 65.8 %].
  const auto summary = read_lines(tmp / "out" / "pose_summary.csv");
  ASSERT_EQ(summary.size(), 4u) << out;
  EXPECT_EQ(summary[0],
            "pose,success_rate_pct,distance_error_mean_pct,distance_error_std_pct,patients,"
            "success_ci95_lo_pct,success_ci95_hi_pct");
  EXPECT_EQ(summary[1], "Frontal,0.0,0.0,0.0,2,0.0,65.8");
  EXPECT_EQ(summary[2].substr(0, 6), "Right,");
  EXPECT_EQ(summary[3].substr(0, 5), "Left,");

  // The curve's columns as the thesis's figure 4.7 has them come first, whatever else follows.
  const auto curve = read_lines(tmp / "out" / "pose_curves" / "P001.csv");
  ASSERT_GE(curve.size(), 2u);
  const std::string thesis_columns =
      "pair,depth_frame_id,color_frame_id,area_px,smoothed_px,mean_px,centroid_x_px,selected,";
  EXPECT_EQ(curve[0].substr(0, thesis_columns.size()), thesis_columns);
}

TEST(Inspect, ReportsEveryProblemNotJustTheFirst) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp.path(), {1, 6, true, 6, 1.0});
  const PatientPaths p(tmp / "P001");
  for (const auto& d : damages()) {
    if (d.name == "truncated_image" || d.name == "corrupt_image" || d.name == "mask_size" ||
        d.name == "empty_ply" || d.name == "non_rigid") {
      d.apply(p);
    }
  }
  const auto r = inspect_dataset(tmp.path());
  EXPECT_GE(r.problem_count(), 5u);
}

TEST(Inspect, UnknownPatientAndMissingDataset) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp.path(), {2, 4, true, 7, 1.0});
  InspectOptions o;
  o.patient = "nobody";
  const auto r = inspect_dataset(tmp.path(), o);
  ASSERT_EQ(r.problems.size(), 1u);
  EXPECT_NE(r.problems[0].message.find("not listed"), std::string::npos);
  const auto missing = inspect_dataset(tmp / "nowhere");
  ASSERT_EQ(missing.problems.size(), 1u);
  EXPECT_NE(missing.problems[0].message.find("missing"), std::string::npos);
  // A listed patient whose folder is gone: that patient fails, the other is still inspected.
  fs::remove_all(tmp / "P002");
  const auto partial = inspect_dataset(tmp.path());
  ASSERT_EQ(partial.patients.size(), 2u);
  EXPECT_TRUE(partial.patients[0].problems.empty());
  ASSERT_EQ(partial.patients[1].problems.size(), 1u);
  EXPECT_NE(partial.patients[1].problems[0].message.find("patient folder is missing"),
            std::string::npos);
}

TEST(Loaders, ThrowDatasetErrorNamingTheFile) {
  TempDir tmp;
  tb::testing::write_fixture_dataset(tmp.path(), {1, 4, true, 8, 1.0});
  const PatientPaths p(tmp / "P001");
  write_all(p.calibration_yaml, "depth: {width: 640\n");
  try {
    Patient::open(tmp.path(), "P001");
    FAIL() << "expected a DatasetError";
  } catch (const DatasetError& e) {
    EXPECT_EQ(e.file(), p.calibration_yaml);
    EXPECT_NE(std::string(e.what()).find("malformed YAML at line"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_ply(tmp / "none.ply"), DatasetError);
  write_all(tmp / "bad.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
            "property float y\nproperty float z\nelement face 1\n"
            "property list uchar int vertex_indices\nend_header\n0 0 0\n3 0 1 2\n");
  try {
    read_ply(tmp / "bad.ply");
    FAIL();
  } catch (const DatasetError& e) {
    EXPECT_NE(std::string(e.what()).find("refers to vertex 1"), std::string::npos) << e.what();
  }
  write_all(tmp / "T.txt", "1 0 0 0\n0 1 0 0\n0 0 1 0\n");
  EXPECT_THROW(read_transform_txt(tmp / "T.txt"), DatasetError);
  // A reflection is orthonormal but not a rotation.
  write_all(tmp / "T.txt", "-1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n");
  EXPECT_THROW(read_transform_txt(tmp / "T.txt"), DatasetError);
}

}  // namespace
}  // namespace tb::io
