// `torsobench clinical`: the clinical measures (docs/clinical.md) of a patient's reference scan,
// and of a mesh when given, against ground_truth/breasts.yaml.
#include <fmt/format.h>

#include <memory>

#include "commands.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/model/clinical.hpp"
#include "pipeline/model/reference_eval.hpp"

namespace tb::app {
namespace {

struct ClinicalArgs {
  std::string dataset, patient, mesh, cloud;
};

void print(const char* what, const model::ClinicalMeasures& m, const model::ClinicalMeasures& t) {
  for (std::size_t s = 0; s < 2; ++s) {
    // The nipple's error split: how far the surface's nipple lies behind the true one, along
    // the way the breast faces, and how far across.
    const Eigen::Vector3d e = m.nipple[s] - t.nipple[s];
    const double behind = -e.dot(m.facing[s]);
    fmt::print(
        "  {:9} {:5}: volume {:7.1f} mL ({:+.1f} %), nipple {:.1f} mm off ({:+.1f} deep, {:.1f} "
        "across; apex {:.1f}), covered {:.0f} %, wall RMS {:.2f} mm\n",
        what, s == 0 ? "left" : "right", m.volume_mm3[s] / 1e3,
        t.volume_mm3[s] > 0 ? 100.0 * (m.volume_mm3[s] - t.volume_mm3[s]) / t.volume_mm3[s] : 0.0,
        e.norm(), behind, (e + behind * m.facing[s]).norm(), (m.apex[s] - t.nipple[s]).norm(),
        m.covered_pct[s], m.wall_rms_mm[s]);
  }
  fmt::print(
      "  {:9} asymmetry {:+.1f} % (truth {:+.1f} %), inter-nipple {:.1f} mm (truth {:.1f}), folds "
      "{:+.1f} mm apart (truth {:+.1f})\n",
      what, m.asymmetry_pct, t.asymmetry_pct, m.inter_nipple_mm, t.inter_nipple_mm,
      m.fold_difference_mm, t.fold_difference_mm);
}

int run_clinical(const ClinicalArgs& a) {
  try {
    const io::Patient patient = io::Patient::open(a.dataset, a.patient);
    const std::optional<model::ReferenceScan> ref = model::load_reference(patient);
    if (!ref || !ref->breasts) {
      fmt::print(stderr, "clinical: {} has no ground_truth/reference.ply and breasts.yaml\n",
                 patient.paths().root.string());
      return 1;
    }
    const model::ClinicalMeasures truth = model::truth_measures(*ref->breasts);
    fmt::print("{}: truth volumes {:.1f} / {:.1f} mL\n", a.patient, truth.volume_mm3[0] / 1e3,
               truth.volume_mm3[1] / 1e3);
    print("reference", model::measure_breasts(ref->mesh.vertices, ref->mesh.faces, *ref->breasts),
          truth);
    if (!a.mesh.empty()) {
      const io::Mesh m = io::read_ply(a.mesh);
      std::optional<io::Mesh> cloud;
      if (!a.cloud.empty()) cloud = io::read_ply(a.cloud);
      print("mesh",
            model::measure_breasts(m.vertices, m.faces, *ref->breasts,
                                   cloud ? &cloud->vertices : nullptr),
            truth);
    }
  } catch (const std::exception& e) {
    fmt::print(stderr, "clinical: {}\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace

Runner add_clinical_command(CLI::App& app) {
  auto a = std::make_shared<ClinicalArgs>();
  auto* cmd = app.add_subcommand(
      "clinical",
      "The clinical measures (breast volumes, asymmetry, nipples) of a patient's reference scan, "
      "and of a mesh in the reference's frame, against ground_truth/breasts.yaml");
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--patient", a->patient, "patient id")->required();
  cmd->add_option("--mesh", a->mesh,
                  "a mesh (PLY) in the frame the reference is placed in (with "
                  "T_frontal_reference.txt: the manual frontal camera's)");
  cmd->add_option("--cloud", a->cloud,
                  "with --mesh: the model's points (PLY, same frame), among which the nipples are "
                  "sought (the mesh smooths them)");
  return [a] { return run_clinical(*a); };
}

}  // namespace tb::app
