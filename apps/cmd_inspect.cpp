#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "commands.hpp"
#include "pipeline/io/inspect.hpp"

namespace tb::app {
namespace {

struct InspectArgs {
  std::string dataset;
  std::string patient;
  bool no_decode = false;
};

std::string intrinsics_line(const io::Intrinsics& k) {
  return fmt::format(
      "{}x{} fx {:.3f} fy {:.3f} cx {:.3f} cy {:.3f} dist [{:.5g} {:.5g} {:.5g} {:.5g} {:.5g}]",
      k.width, k.height, k.fx, k.fy, k.cx, k.cy, k.distortion[0], k.distortion[1], k.distortion[2],
      k.distortion[3], k.distortion[4]);
}

void print_stream(const char* name, const io::StreamSummary& s) {
  fmt::print("  {:<6} {:>5} frames, {:.2f} s, {:.2f} Hz mean\n", name, s.frames, s.span_s(),
             s.mean_rate_hz());
}

void print_patient(const io::PatientInspection& p) {
  fmt::print("patient {}\n", p.id);
  if (p.info) {
    fmt::print("  site {}, sensor {}, nominal {:.1f} Hz\n",
               p.info->site.empty() ? "-" : p.info->site, p.info->sensor, p.info->frame_rate_hz);
  }
  print_stream("depth", p.depth);
  print_stream("color", p.color);
  if (p.calibration) {
    const auto& c = *p.calibration;
    fmt::print("  calibration depth {}\n", intrinsics_line(c.depth));
    fmt::print("              color {}\n", intrinsics_line(c.color));
    fmt::print("              T_color_depth t = ({:.3f}, {:.3f}, {:.3f}) mm, depth unit {} mm\n",
               c.T_color_depth(0, 3), c.T_color_depth(1, 3), c.T_color_depth(2, 3),
               c.depth_unit_mm);
  }
  std::string masks;
  for (const auto& m : p.masks) masks += (masks.empty() ? "" : " ") + m;
  fmt::print("  annotations: poses {}{}, masks [{}]\n", p.has_poses ? "yes" : "no",
             p.has_manual_picks ? " (with manual picks)" : "", masks);
  if (p.has_reference) {
    fmt::print("  reference: {} points, {} triangles{}\n", p.reference_points,
               p.reference_triangles, p.has_T_frontal_reference ? ", T_frontal_reference" : "");
  } else {
    fmt::print("  reference: none\n");
  }
  if (p.has_frames_csv || p.label_images > 0) {
    fmt::print("  synthetic truth: frames.csv {}, {} label images\n",
               p.has_frames_csv ? "yes" : "no", p.label_images);
  }
  for (const auto& problem : p.problems) fmt::print("  PROBLEM {}\n", problem.to_string());
}

}  // namespace

Runner add_inspect_command(CLI::App& app) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect",
      "Validate a dataset (format v1) and summarise each patient; exits 1 on any problem");
  cmd->add_option("--dataset", args->dataset, "dataset folder (holds dataset.yaml)")->required();
  cmd->add_option("--patient", args->patient, "inspect only this patient id");
  cmd->add_flag("--no-decode", args->no_decode,
                "skip decoding every image (faster; misses corrupt or truncated frames)");
  return [args]() {
    io::InspectOptions options;
    if (!args->patient.empty()) options.patient = args->patient;
    options.decode_images = !args->no_decode;
    const io::DatasetInspection r = io::inspect_dataset(args->dataset, options);
    if (r.info) {
      fmt::print("dataset {} ({}), {} patients\n", r.info->name, r.info->format,
                 r.info->patients.size());
    }
    for (const auto& problem : r.problems) fmt::print("PROBLEM {}\n", problem.to_string());
    for (const auto& p : r.patients) print_patient(p);
    const std::size_t n = r.problem_count();
    if (n == 0) {
      fmt::print("OK: no problems found\n");
      return 0;
    }
    fmt::print(stderr, "{} problem{} found\n", n, n == 1 ? "" : "s");
    return 1;
  };
}

}  // namespace tb::app
