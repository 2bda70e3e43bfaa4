#pragma once

// Recordings in the layouts researchers have, to and from dataset format v1 (`torsobench import`
// and `torsobench export`; README, "Bring your own recording").
//
// The TUM RGB-D layout (Sturm et al. 2012, the common one): `rgb.txt` and `depth.txt` list one
// frame per line as `<timestamp in s> <file>` (lines starting with `#` are comments), the files
// under `rgb/` and `depth/`; depth is 16-bit PNG in counts of `depth_unit_mm` (TUM: 5000 counts
// a metre, 0.2 mm). torsobench's extras, written by `export` and read back when present:
// `calibration.yaml` (dataset v1's), `annotations/` and `ground_truth/` (copied as they are).
//
// The OpenNI dump layout of the thesis's era (thesis §4.1: every frame a PNG named by its id and
// its timestamp in milliseconds): `depth_<id>_<ms>.png` and `rgb_<id>_<ms>.png` (or `color_`,
// `colour_`, `image_`; PNG or JPEG) in one folder, or the same names without the prefix in
// `depth/` and `rgb/` (`color/`, ...). Ids are kept as written; `-` may stand for `_`. With the
// same extras as the TUM layout.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/io/calibration.hpp"
#include "pipeline/io/ply.hpp"

namespace tb::io {

// A reference scan as researchers get it: OBJ (v / f lines; polygons fanned into triangles;
// texture and normal indices ignored), STL (binary or ASCII; shared corners merged) or PLY, in
// `unit_mm` millimetres per unit, its axes mapped by `axes` (three of x y z, each optionally
// negated: the scan's coordinate that becomes torsobench's x, y and z; "x,-z,y" maps a scan's
// point (x, y, z) to (x, -z, y)). Throws DatasetError naming the file (and line) on bad input.
struct ReferenceImport {
  double unit_mm = 1.0;
  std::string axes = "x,y,z";
};

// How an input's depth frames hold their depth.
enum class DepthEncoding {
  Counts,           // 16-bit PNG, counts of depth_unit_mm (1 mm, 0.1 mm, TUM's 0.2 mm), 0 = none
  KinectDisparity,  // 16-bit PNG of the Kinect v1's raw 11-bit disparity d: z = 1 / (-0.0030711016
                    // d + 3.3309495161) m (N. Burrus); 0 and 2047 = none
  FloatMetres,      // single-channel float TIFF or PFM, metres; 0, negative, NaN, inf = none
};
const char* to_string(DepthEncoding encoding);  // "counts", "kinect-disparity", "float-metres"
std::optional<DepthEncoding> parse_depth_encoding(const std::string& text);

// Burrus's fit of the Kinect v1's raw disparity to depth (docs/importing.md).
inline constexpr double kBurrusA = -0.0030711016, kBurrusB = 3.3309495161;  // 1/m per count, 1/m
inline constexpr int kKinectDisparityNone = 2047;
// Millimetres (unrounded) of a raw disparity; 0 for none and for depths beyond 65,535 mm.
double kinect_disparity_to_mm(int disparity);
// The raw disparity nearest a depth in millimetres; kKinectDisparityNone for 0 (none).
int kinect_mm_to_disparity(double mm);

struct ImportOptions {
  std::string patient;            // the patient id to create
  std::string site = "imported";  // patient.yaml's site
  std::string dataset_name;       // dataset.yaml's name when the dataset is new (default: id)
  // The input's depth count with DepthEncoding::Counts; absent, the layout's own (TUM: 1/5000 m,
  // OpenNI: 1 mm).
  std::optional<double> depth_unit_mm;
  DepthEncoding depth_encoding = DepthEncoding::Counts;
  bool mirrored = false;  // the images are mirrored left-right (some OpenNI drivers)
  // The calibration: dataset v1's calibration.yaml, an OpenCV FileStorage file (camera_matrix,
  // distortion_coefficients, image_width, image_height) or a ROS camera_info YAML; for the two
  // single-camera kinds the depth is taken as registered to the colour camera (both intrinsics
  // the same, T_color_depth the identity). Absent: the input's calibration.yaml, else the Kinect
  // v1 defaults.
  std::optional<std::filesystem::path> calibration;
  // A reference scan to write as ground_truth/reference.ply (read_reference_scan).
  std::optional<std::filesystem::path> reference;
  ReferenceImport reference_options;
};

struct ImportSummary {
  std::filesystem::path patient_dir;
  int depth_frames = 0, color_frames = 0;
  bool copied_annotations = false, copied_ground_truth = false;
  std::string calibration_from;  // what the calibration came from
};

// Reads a calibration in any of the kinds ImportOptions::calibration names. Throws DatasetError
// naming the file when it is none of them or a value is impossible.
Calibration read_any_calibration(const std::filesystem::path& file);

// Imports one TUM-layout recording into `dataset_dir` as patient options.patient (the dataset
// is created, or the patient added to it; an existing patient folder is an error). Frame ids
// are the lines' order in each list (zero-padded to 5 digits); timestamps below 1e6 s are taken
// as they are, epoch ones (TUM's) count from the whole second before the first frame of either
// stream. Depth is written in millimetres (rounded). Throws DatasetError naming the file and line
// on bad input.
ImportSummary import_tum(const std::filesystem::path& input_dir,
                         const std::filesystem::path& dataset_dir, const ImportOptions& options);

// Imports one OpenNI dump (ids kept; timestamps in ms as they are, epoch ones from the whole
// second before the first frame of either stream) as ImportOptions says; as import_tum.
ImportSummary import_openni(const std::filesystem::path& input_dir,
                            const std::filesystem::path& dataset_dir, const ImportOptions& options);

Mesh read_reference_scan(const std::filesystem::path& file, const ReferenceImport& options = {});

// Writes patient `patient` of `dataset_dir` in the TUM layout into `out_dir`, with the extras:
// depth as 5000 counts a metre (exact for millimetres), timestamps the frame's milliseconds in
// seconds, the colour files as they are.
void export_tum(const std::filesystem::path& dataset_dir, const std::string& patient,
                const std::filesystem::path& out_dir);

// Writes patient `patient` of `dataset_dir` as a flat OpenNI dump into `out_dir`, with the
// extras: depth as millimetres (Counts, exact), the raw disparity nearest each depth
// (KinectDisparity: within half a disparity step, about 1.5 mm at 1 m) or float metres in TIFF
// (FloatMetres, exact to the millimetre).
void export_openni(const std::filesystem::path& dataset_dir, const std::string& patient,
                   const std::filesystem::path& out_dir, DepthEncoding encoding);

}  // namespace tb::io
