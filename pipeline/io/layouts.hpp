#pragma once

// Recordings in the layouts researchers have, to and from dataset format v1 (`torsobench import`
// and `torsobench export`; README, "Bring your own recording").
//
// The TUM RGB-D layout (Sturm et al. 2012, the common one): `rgb.txt` and `depth.txt` list one
// frame per line as `<timestamp in s> <file>` (lines starting with `#` are comments), the files
// under `rgb/` and `depth/`; depth is 16-bit PNG in counts of `depth_unit_mm` (TUM: 5000 counts
// a metre, 0.2 mm). torsobench's extras, written by `export` and read back when present:
// `calibration.yaml` (dataset v1's), `annotations/` and `ground_truth/` (copied as they are).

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

struct ImportOptions {
  std::string patient;            // the patient id to create
  std::string site = "imported";  // patient.yaml's site
  std::string dataset_name;       // dataset.yaml's name when the dataset is new (default: id)
  double depth_unit_mm = 0.2;     // the input's depth count (TUM: 1/5000 m)
  bool mirrored = false;          // the images are mirrored left-right (some OpenNI drivers)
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

Mesh read_reference_scan(const std::filesystem::path& file, const ReferenceImport& options = {});

// Writes patient `patient` of `dataset_dir` in the TUM layout into `out_dir`, with the extras:
// depth as 5000 counts a metre (exact for millimetres), timestamps the frame's milliseconds in
// seconds, the colour files as they are.
void export_tum(const std::filesystem::path& dataset_dir, const std::string& patient,
                const std::filesystem::path& out_dir);

}  // namespace tb::io
