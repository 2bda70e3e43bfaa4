// `torsobench import` and `torsobench export`: a recording in another layout to and from dataset
// format v1 (pipeline/io/layouts.hpp).
#include <fmt/format.h>

#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "pipeline/io/errors.hpp"
#include "pipeline/io/inspect.hpp"
#include "pipeline/io/layouts.hpp"

namespace tb::app {
namespace {

struct ImportArgs {
  std::string layout = "tum";
  std::string input, dataset, calibration, name, reference;
  std::string depth_encoding = "counts";
  double depth_unit_mm = 0.0;  // 0: not given (the layout's own)
  io::ImportOptions options;
};

const std::vector<std::string> kEncodings = {"counts", "kinect-disparity", "float-metres"};

int run_import(const ImportArgs& a) {
  io::ImportOptions o = a.options;
  if (!a.calibration.empty()) o.calibration = a.calibration;
  if (!a.reference.empty()) o.reference = a.reference;
  o.dataset_name = a.name;
  o.depth_encoding = *io::parse_depth_encoding(a.depth_encoding);  // CLI11 checked the name
  if (a.depth_unit_mm > 0.0) o.depth_unit_mm = a.depth_unit_mm;
  if (a.depth_unit_mm > 0.0 && o.depth_encoding != io::DepthEncoding::Counts) {
    fmt::print(stderr, "import: --depth-unit-mm is for --depth-encoding counts only\n");
    return 2;
  }
  try {
    const io::ImportSummary s = a.layout == "openni" ? io::import_openni(a.input, a.dataset, o)
                                                     : io::import_tum(a.input, a.dataset, o);
    fmt::print("imported {} depth and {} colour frames into {} (calibration: {}{}{})\n",
               s.depth_frames, s.color_frames, s.patient_dir.string(), s.calibration_from,
               s.copied_annotations ? "; annotations copied" : "",
               s.copied_ground_truth ? "; ground truth copied" : "");
  } catch (const io::DatasetError& e) {
    fmt::print(stderr, "import: {}\n", e.what());
    return 1;
  }
  // What `inspect` says of the new patient: a recording that imports but does not validate is
  // a failed import.
  const io::PatientInspection p = io::inspect_patient(a.dataset, o.patient);
  for (const auto& problem : p.problems) fmt::print(stderr, "PROBLEM {}\n", problem.to_string());
  if (!p.problems.empty()) return 1;
  fmt::print("inspect: {} is a valid dataset v1 patient\n", o.patient);
  return 0;
}

struct ExportArgs {
  std::string layout = "tum";
  std::string depth_encoding = "counts";
  std::string dataset, patient, out;
};

int run_export(const ExportArgs& a) {
  const io::DepthEncoding encoding = *io::parse_depth_encoding(a.depth_encoding);
  if (a.layout == "tum" && encoding != io::DepthEncoding::Counts) {
    fmt::print(stderr,
               "export: the TUM layout's depth is counts (--depth-encoding is for "
               "--layout openni)\n");
    return 2;
  }
  try {
    if (a.layout == "openni") {
      io::export_openni(a.dataset, a.patient, a.out, encoding);
    } else {
      io::export_tum(a.dataset, a.patient, a.out);
    }
  } catch (const io::DatasetError& e) {
    fmt::print(stderr, "export: {}\n", e.what());
    return 1;
  }
  fmt::print("wrote {} in the {} layout to {}{}\n", a.patient,
             a.layout == "openni" ? "OpenNI dump" : "TUM RGB-D", a.out,
             a.layout == "openni" ? std::string(" (depth: ") + a.depth_encoding + ")" : "");
  return 0;
}

}  // namespace

Runner add_import_command(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  auto* cmd = app.add_subcommand(
      "import",
      "Import a recording in another layout (TUM RGB-D: rgb.txt, depth.txt, rgb/, depth/; or an "
      "OpenNI dump: depth_<id>_<ms>.png, rgb_<id>_<ms>.png) as a new patient of a dataset v1, "
      "and validate it as `inspect` does");
  cmd->add_option("--layout", a->layout, "input layout: tum or openni")
      ->capture_default_str()
      ->check(CLI::IsMember({"tum", "openni"}));
  cmd->add_option("--depth-encoding", a->depth_encoding,
                  "the input's depth: counts (16-bit PNG, times --depth-unit-mm), "
                  "kinect-disparity (the Kinect v1's raw 11-bit disparity) or float-metres "
                  "(float TIFF or PFM)")
      ->capture_default_str()
      ->check(CLI::IsMember(kEncodings));
  cmd->add_option("--input", a->input, "the recording's folder")->required();
  cmd->add_option("--out", a->dataset, "dataset folder (created, or the patient added)")
      ->required();
  cmd->add_option("--patient", a->options.patient, "the new patient's id")->required();
  cmd->add_option("--calibration", a->calibration,
                  "dataset v1 calibration.yaml, OpenCV FileStorage YAML/XML or ROS camera_info "
                  "YAML (default: the input's calibration.yaml, else the Kinect v1 defaults)");
  cmd->add_option("--depth-unit-mm", a->depth_unit_mm,
                  "millimetres per depth count of the input (default: the layout's: TUM 0.2, "
                  "OpenNI 1; 0.1 for tenths of a millimetre)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--mirrored", a->options.mirrored, "the images are mirrored left-right");
  cmd->add_option("--reference", a->reference,
                  "a reference scan (OBJ, STL or PLY) to write as ground_truth/reference.ply, in "
                  "its own frame (the sweep aligns it to the frontal views)");
  cmd->add_option("--reference-unit-mm", a->options.reference_options.unit_mm,
                  "millimetres per unit of the reference scan (1000 for metres)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--reference-axes", a->options.reference_options.axes,
                  "the scan's coordinates that become x, y, z, each optionally negated "
                  "(e.g. x,-z,y)")
      ->capture_default_str();
  cmd->add_option("--site", a->options.site, "patient.yaml's site")->capture_default_str();
  cmd->add_option("--name", a->name, "dataset.yaml's name for a new dataset (default: the id)");
  return [a] { return run_import(*a); };
}

Runner add_export_command(CLI::App& app) {
  auto a = std::make_shared<ExportArgs>();
  auto* cmd = app.add_subcommand(
      "export",
      "Write a dataset v1 patient in another layout (TUM RGB-D or an OpenNI dump, with its "
      "calibration.yaml, annotations/ and ground_truth/ beside it), e.g. to try `import` offline");
  cmd->add_option("--layout", a->layout, "output layout: tum or openni")
      ->capture_default_str()
      ->check(CLI::IsMember({"tum", "openni"}));
  cmd->add_option("--depth-encoding", a->depth_encoding,
                  "openni: counts (millimetres), kinect-disparity (the nearest raw 11-bit "
                  "disparity) or float-metres (float TIFF)")
      ->capture_default_str()
      ->check(CLI::IsMember(kEncodings));
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--patient", a->patient, "patient id")->required();
  cmd->add_option("--out", a->out, "output folder (created)")->required();
  return [a] { return run_export(*a); };
}

}  // namespace tb::app
