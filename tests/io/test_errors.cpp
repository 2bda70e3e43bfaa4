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
#include "tests/support/run_cli.hpp"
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

// An ASCII PLY of a triangle: `vertex_props` and `face_props` are header lines, `body` the data.
std::string ascii_ply(const std::string& vertex_props, const std::string& body,
                      const std::string& face_block = "") {
  return "ply\nformat ascii 1.0\nelement vertex 3\n" + vertex_props + face_block + "end_header\n" +
         body;
}
const std::string kXyz = "property float x\nproperty float y\nproperty float z\n";
const std::string kFaceInt = "element face 1\nproperty list uchar int vertex_indices\n";

// A binary little-endian PLY of one vertex whose x, y, z are doubles.
std::string binary_double_vertex(double x, double y, double z) {
  std::string s =
      "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n"
      "property double y\nproperty double z\nend_header\n";
  for (const double v : {x, y, z}) s.append(reinterpret_cast<const char*>(&v), sizeof v);
  return s;
}

// Sets the width and height that a PNG's IHDR declares (the CRC goes stale: a decoder that got
// that far would say so, which is the point of refusing before decoding).
void patch_png_size(const fs::path& f, std::uint32_t w, std::uint32_t h) {
  std::string s = read_all(f);
  for (int i = 0; i < 4; ++i) {
    s[static_cast<std::size_t>(16 + i)] = static_cast<char>((w >> (24 - 8 * i)) & 0xFF);
    s[static_cast<std::size_t>(20 + i)] = static_cast<char>((h >> (24 - 8 * i)) & 0xFF);
  }
  write_all(f, s);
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
      // PLY values against their declared types and the elements they index (issue #19).
      {"ply_negative_list_count",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, ascii_ply(kXyz + "property list int int extra\n",
                                              "0 0 0 -1\n1 0 0 0\n0 1 0 0\n"));
         return p.reference_ply;
       },
       "vertex 0: list 'extra' has count -1 (negative)"},
      {"ply_negative_face_count",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   ascii_ply(kXyz, "0 0 0\n1 0 0\n0 1 0\n-1 0 1 2\n",
                             "element face 1\nproperty list char int vertex_indices\n"));
         return p.reference_ply;
       },
       "face 0: list 'vertex_indices' has count -1 (negative)"},
      {"ply_negative_count_in_a_skipped_element",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   "ply\nformat binary_little_endian 1.0\nelement vertex 3\n" + kXyz +
                       "element extra 1\nproperty list char int values\nend_header\n" +
                       std::string(36, '\0') + "\xff");
         return p.reference_ply;
       },
       "extra 0: list 'values' has count -1 (negative)"},
      {"ply_list_count_beyond_the_file",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, ascii_ply(kXyz, "0 0 0\n1 0 0\n0 1 0\n200000000 0 1 2\n",
                                              "element face 1\nproperty list int int "
                                              "vertex_indices\n"));
         return p.reference_ply;
       },
       "has count 200000000, more than the rest of the file holds"},
      {"ply_float_count_type",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   ascii_ply(kXyz, "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
                             "element face 1\nproperty list float int vertex_indices\n"));
         return p.reference_ply;
       },
       "list count type 'float' is not an integer type"},
      {"ply_colour_out_of_range",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, ascii_ply(kXyz + "property float red\nproperty float green\n"
                                                     "property float blue\n",
                                              "0 0 0 300 0 0\n1 0 0 0 0 0\n0 1 0 0 0 0\n"));
         return p.reference_ply;
       },
       "vertex 0 property 'red': colour 300 is outside [0, 255]"},
      {"ply_ascii_float_overflow",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, ascii_ply(kXyz, "1e39 0 0\n1 0 0\n0 1 0\n"));
         return p.reference_ply;
       },
       "vertex 0 property 'x': 1e+39 is outside the float range"},
      {"ply_binary_double_overflows_float",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, binary_double_vertex(0.0, 1e300, 0.0));
         return p.reference_ply;
       },
       "vertex 0 property 'y': 1e+300 is outside the float range"},
      {"ply_fractional_index",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   ascii_ply(kXyz, "0 0 0\n1 0 0\n0 1 0\n3 0.2 1.9 2.99\n", kFaceInt));
         return p.reference_ply;
       },
       "'0.2' is not of type int"},
      {"ply_index_out_of_range",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, ascii_ply(kXyz, "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", kFaceInt));
         return p.reference_ply;
       },
       "face 0 refers to vertex 7, but the vertex indices are 0..2"},
      {"ply_list_where_scalar_expected",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   ascii_ply("property list uchar float x\nproperty float y\nproperty float z\n",
                             "1 5 0 0\n1 5 0 0\n1 5 0 0\n"));
         return p.reference_ply;
       },
       "vertex property 'x' is a list; a scalar is expected"},
      {"ply_two_vertex_elements",
       [](const PatientPaths& p) {
         write_all(p.reference_ply, "ply\nformat ascii 1.0\nelement vertex 1\n" + kXyz +
                                        "element vertex 3\n" + kXyz + kFaceInt +
                                        "end_header\n0 0 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n");
         return p.reference_ply;
       },
       "a second 'vertex' element"},
      {"ply_duplicate_property",
       [](const PatientPaths& p) {
         write_all(p.reference_ply,
                   ascii_ply(kXyz + "property float x\n", "0 0 0 0\n1 0 0 0\n0 1 0 0\n"));
         return p.reference_ply;
       },
       "declares property 'x' twice"},
      {"ply_element_without_properties",  // found by scripts/fuzz.sh: looped 2e11 times
       [](const PatientPaths& p) {
         write_all(p.reference_ply, read_all(fs::path(TORSOBENCH_FUZZ_REGRESSIONS) / "ply" /
                                             "element_without_properties"));
         return p.reference_ply;
       },
       "element 'junk' declares 222222222818 records but no properties"},
      // YAML structure and size.
      {"yaml_duplicate_key",
       [](const PatientPaths& p) {
         replace_in_file(p.calibration_yaml, "  fy:", "  fx: 1\n  fy:");
         return p.calibration_yaml;
       },
       "duplicate key 'fx'"},
      {"yaml_key_not_a_scalar",
       [](const PatientPaths& p) {
         write_all(p.patient_yaml, read_all(p.patient_yaml) + "? [a, b]\n: 1\n");
         return p.patient_yaml;
       },
       "a key must be a plain value, not a list or a mapping"},
      {"yaml_too_large",
       [](const PatientPaths& p) {
         // sparse: a gigabyte of zeros costs no disk and must cost no memory either
         fs::resize_file(p.patient_yaml, std::uintmax_t{1} << 30);
         return p.patient_yaml;
       },
       "YAML file is 1073741824 bytes, more than the 16777216-byte limit"},
      {"yaml_too_deep",
       [](const PatientPaths& p) {
         write_all(p.patient_yaml, read_all(p.patient_yaml) + "deep: " + std::string(100, '[') +
                                       std::string(100, ']') + "\n");
         return p.patient_yaml;
       },
       "nested deeper than 64 levels"},
      {"yaml_alias_bomb",
       [](const PatientPaths& p) {
         std::string bomb = "a0: &a0 [x, x, x, x, x, x, x, x, x, x]\n";
         for (int i = 1; i <= 7; ++i) {
           const std::string prev = "*a" + std::to_string(i - 1);
           bomb += "a" + std::to_string(i) + ": &a" + std::to_string(i) + " [";
           for (int k = 0; k < 10; ++k) bomb += (k ? ", " : "") + prev;
           bomb += "]\n";
         }
         write_all(p.calibration_yaml, read_all(p.calibration_yaml) + bomb);
         return p.calibration_yaml;
       },
       "values once aliases are expanded"},
      // Images refused by their declared size, before decoding.
      {"png_declares_60000_square",
       [](const PatientPaths& p) {
         const fs::path f = first_file(p.depth_dir);
         patch_png_size(f, 60000, 60000);
         return f;
       },
       "image header declares 60000x60000, outside 1..8192 a side"},
      {"jpeg_declares_60000_square",
       [](const PatientPaths& p) {
         const fs::path f = first_file(p.color_dir);
         std::vector<unsigned char> jpg;
         cv::imencode(".jpg", cv::Mat(8, 8, CV_8UC3, cv::Scalar(1, 2, 3)), jpg);
         for (std::size_t i = 2; i + 8 < jpg.size(); ++i) {
           if (jpg[i] == 0xFF && jpg[i + 1] == 0xC0) {  // SOF0: height, width after 5 bytes
             jpg[i + 5] = jpg[i + 7] = 0xEA;
             jpg[i + 6] = jpg[i + 8] = 0x60;
             break;
           }
         }
         write_all(f, std::string(jpg.begin(), jpg.end()));
         return f;
       },
       "image header declares 60000x60000, outside 1..8192 a side"},
      {"timestamp_beyond_64_bits",
       [](const PatientPaths& p) {
         const fs::path f = p.depth_dir / "099_123456789012345678901.png";
         fs::copy_file(first_file(p.depth_dir), f);
         return f;
       },
       "at most 18 digits"},
      {"transform_non_finite",
       [](const PatientPaths& p) {
         write_all(p.T_frontal_reference_txt, "1 0 0 0\n0 1 0 0\n0 0 1 nan\n0 0 0 1\n");
         return p.T_frontal_reference_txt;
       },
       "non-finite number 'nan'"},
      {"transform_too_few_numbers",
       [](const PatientPaths& p) {
         write_all(p.T_frontal_reference_txt, "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
         return p.T_frontal_reference_txt;
       },
       "has 15 numbers; expected 16"},
      {"mask_size",
       [](const PatientPaths& p) {
         cv::imwrite(p.mask("rPC_L").string(), cv::Mat(240, 320, CV_8UC1, cv::Scalar(0)));
         return p.mask("rPC_L");
       },
       "expected 640x480"},
  };
}

class DamagedDataset : public ::testing::TestWithParam<Damage> {};

using tb::testing::run_cli;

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
