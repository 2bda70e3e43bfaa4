#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "eval/distances.hpp"
#include "eval/rigid_align.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"

namespace tb::app {
namespace {

struct DistanceArgs {
  std::string reference;
  std::string model;
  std::string align;  // known | icp | none; default: known with --transform, else none
  std::string transform;
  std::string csv;
  std::string distances_ply;
  std::string reference_distances_ply;
  std::string target = "auto";
  std::string limit = "none";
  double max_distance_mm = 0.0;
};

const char* limit_name(eval::LimitMode m) {
  switch (m) {
    case eval::LimitMode::None:
      return "none";
    case eval::LimitMode::Clamp:
      return "clamp";
    case eval::LimitMode::Crop:
      return "crop";
  }
  return "?";
}

void print_row(const eval::OneSided& d) {
  const auto& s = d.stats;
  fmt::print(
      "{:<20} {:>8} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f}  {}\n",
      d.direction, s.count, s.mean, s.median, s.rms, s.std, s.p90, s.p95, s.p99, s.max,
      d.to_mesh ? "to mesh" : "to cloud");
}

void write_csv(const std::string& file, const eval::Comparison& c, const eval::DistanceOptions& o) {
  std::string text =
      "direction,points,mean_mm,median_mm,rms_mm,std_mm,p90_mm,p95_mm,p99_mm,max_mm,"
      "target,limit,limit_mm,excluded_points\n";
  for (const eval::OneSided* d : {&c.reference_to_model, &c.model_to_reference}) {
    const auto& s = d->stats;
    text += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", d->direction, s.count,
                        io::shortest(s.mean), io::shortest(s.median), io::shortest(s.rms),
                        io::shortest(s.std), io::shortest(s.p90), io::shortest(s.p95),
                        io::shortest(s.p99), io::shortest(s.max), d->to_mesh ? "mesh" : "cloud",
                        limit_name(o.limit),
                        o.limit == eval::LimitMode::None ? "" : io::shortest(o.max_mm), d->cropped);
  }
  io::write_text_file(file, text);
}

void write_scalar_ply(const std::string& file, const std::vector<Eigen::Vector3f>& points,
                      const eval::OneSided& d) {
  io::Mesh cloud;
  cloud.vertices = points;
  io::Mesh::ScalarField f{"distance_mm", {}};
  f.values.reserve(d.distances.size());
  for (const double v : d.distances) f.values.push_back(static_cast<float>(v));
  cloud.scalars.push_back(std::move(f));
  io::write_ply(file, cloud);
}

}  // namespace

Runner add_distance_command(CLI::App& app) {
  auto a = std::make_shared<DistanceArgs>();
  CLI::App* cmd = app.add_subcommand(
      "distance", "Distances between a reference scan and a model, both directions (mm)");
  cmd->add_option("--reference", a->reference, "reference surface (PLY mesh or cloud), e.g. 3dMD")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--model", a->model, "model (PLY mesh or cloud), e.g. the merged Kinect model")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option(
         "--align", a->align,
         "known: apply --transform; icp: fine rigid alignment of the reference to the model "
         "(from --transform if given); none. Default: known with --transform, else none")
      ->check(CLI::IsMember({"known", "icp", "none"}));
  cmd->add_option("--transform", a->transform,
                  "4x4 T_model_reference text file (e.g. ground_truth/T_frontal_reference.txt)")
      ->check(CLI::ExistingFile);
  cmd->add_option("--target", a->target,
                  "auto: to the triangles when the target is a mesh, else nearest point; cloud "
                  "(C2C); mesh (C2M)")
      ->check(CLI::IsMember({"auto", "cloud", "mesh"}))
      ->capture_default_str();
  cmd->add_option("--limit", a->limit, "none, or clamp / crop distances above --max-distance")
      ->check(CLI::IsMember({"none", "clamp", "crop"}))
      ->capture_default_str();
  cmd->add_option("--max-distance", a->max_distance_mm, "limit for --limit clamp|crop (mm)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--csv", a->csv, "write one row per direction to this CSV file");
  cmd->add_option("--distances-ply", a->distances_ply,
                  "write the model's points with a distance_mm scalar field (model_to_reference)");
  cmd->add_option("--reference-distances-ply", a->reference_distances_ply,
                  "write the aligned reference's points with a distance_mm scalar field");

  return [a]() {
    if (a->align.empty()) a->align = a->transform.empty() ? "none" : "known";
    if (a->align == "known" && a->transform.empty()) {
      throw std::runtime_error("--align known needs --transform T.txt");
    }
    if (a->limit != "none" && !(a->max_distance_mm > 0.0)) {
      throw std::runtime_error("--limit " + a->limit + " needs --max-distance MM");
    }
    io::Mesh reference = io::read_ply(a->reference);
    const io::Mesh model = io::read_ply(a->model);

    Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
    if (!a->transform.empty() && a->align != "none") T = io::read_transform_txt(a->transform);
    if (a->align == "icp") {
      const eval::AlignResult r = eval::align_rigid(reference.vertices, model.vertices, T);
      fmt::print("alignment: icp, {} iterations, {}, inlier RMS {:.4f} mm over {} pairs\n",
                 r.iterations, r.converged ? "converged" : "NOT converged", r.inlier_rms_mm,
                 r.inliers);
      T = r.T_target_source;
    } else if (a->align == "known") {
      fmt::print("alignment: known, {}\n", a->transform);
    } else {
      fmt::print("alignment: none\n");
    }
    reference.vertices = eval::transformed(reference.vertices, T);

    eval::DistanceOptions o;
    o.target = a->target == "cloud"  ? eval::TargetKind::Cloud
               : a->target == "mesh" ? eval::TargetKind::Mesh
                                     : eval::TargetKind::Auto;
    o.limit = a->limit == "clamp"  ? eval::LimitMode::Clamp
              : a->limit == "crop" ? eval::LimitMode::Crop
                                   : eval::LimitMode::None;
    o.max_mm = a->max_distance_mm;
    const eval::Comparison c = eval::compare_surfaces({reference.vertices, reference.faces},
                                                      {model.vertices, model.faces}, o);
    fmt::print("reference: {} points, {} triangles; model: {} points, {} triangles\n",
               reference.vertices.size(), reference.faces.size(), model.vertices.size(),
               model.faces.size());
    if (o.limit != eval::LimitMode::None) {
      fmt::print("limit: {} at {} mm ({} / {} values {})\n", limit_name(o.limit), o.max_mm,
                 c.reference_to_model.cropped + c.reference_to_model.clamped,
                 c.model_to_reference.cropped + c.model_to_reference.clamped,
                 o.limit == eval::LimitMode::Crop ? "left out" : "clamped");
    }
    fmt::print("{:<20} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n", "direction (mm)",
               "points", "mean", "median", "rms", "std", "p90", "p95", "p99", "max");
    print_row(c.reference_to_model);
    print_row(c.model_to_reference);
    fmt::print("Hausdorff (symmetric) {:.4f} mm; Chamfer (sum of the two means) {:.4f} mm\n",
               c.hausdorff_mm, c.chamfer_mm);
    if (!a->csv.empty()) write_csv(a->csv, c, o);
    if (!a->distances_ply.empty())
      write_scalar_ply(a->distances_ply, model.vertices, c.model_to_reference);
    if (!a->reference_distances_ply.empty()) {
      write_scalar_ply(a->reference_distances_ply, reference.vertices, c.reference_to_model);
    }
    return 0;
  };
}

}  // namespace tb::app
