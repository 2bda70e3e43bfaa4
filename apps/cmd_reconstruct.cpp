#include <fmt/format.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <thread>

#include "commands.hpp"
#include "eval/distances.hpp"
#include "method_config.hpp"
#include "options.hpp"
#include "pipeline/io/ply.hpp"
#include "pipeline/io/transform_io.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/reference_eval.hpp"
#include "pipeline/model/stage_options.hpp"
#include "pipeline/surface/surface.hpp"
#include "reports/csv.hpp"
#include "scenarios/scenario.hpp"

namespace tb::app {
namespace {

namespace fs = std::filesystem;

struct ReconstructArgs {
  std::string dataset, patient, scenario = "S2", profile = "default", out, scenario_dir;
  std::vector<std::string> methods = {"M3"};
  std::vector<std::string> params;  // key=value overrides of the method's parameters
  bool save_clouds = false;
  bool mesh = false;  // also the surface (pipeline/surface), model_mesh.ply
  surface::SurfaceOptions mesh_options;
  std::string stages;  // a YAML file with `stages:`
};

io::Mesh as_mesh(const cloud::ViewCloud& c) {
  io::Mesh m;
  m.vertices = c.points;
  if (c.rgb.size() == c.points.size()) m.colors = c.rgb;
  return m;
}

// Shortest round-trip text; empty for a missing or non-finite value.
std::string num(double v) { return std::isfinite(v) ? io::shortest(v) : ""; }
std::string opt(const std::optional<double>& v) { return v ? num(*v) : ""; }

// Writes one method's outputs into `out` and prints its summary; returns the status.
int write_outputs(const ReconstructArgs& a, const std::string& method,
                  const scenarios::Scenario& sc, const std::optional<model::ReferenceScan>& ref,
                  const model::Reconstruction& r, const fs::path& out) {
  fs::create_directories(out);
  reports::CsvTable t;
  t.header = {"view",
              "method",
              "profile",
              "converged",
              "reason",
              "iterations",
              "fitness",
              "time_ms",
              "identity_flag",
              "rotation_error_deg",
              "translation_error_mm",
              "status",
              "message",
              "iteration_cap_hit",
              "inlier_rms_mm",
              "frame_id",
              "pre_rotation_deg",
              "keypoints_source",
              "keypoints_target",
              "coarse_reason",
              "coarse_iterations",
              "coarse_time_ms",
              "coarse_accepted",
              "total_time_ms",
              "pre_rotation_error_deg",
              "pre_translation_error_mm",
              "coarse_rotation_error_deg",
              "coarse_translation_error_mm"};
  for (const auto* lr : {&r.left, &r.right}) {
    const reg::ViewRegistration& v = lr->registration;
    const bool left = lr == &r.left;
    t.rows.push_back({left ? "L" : "R",
                      method,
                      a.profile,
                      v.fine.converged ? "true" : "false",
                      v.fine.reason,
                      std::to_string(v.fine.iterations),
                      num(v.fine.fitness),
                      num(v.fine.time_ms),
                      v.fine.identity_flag ? "true" : "false",
                      opt(lr->rotation_error_deg),
                      opt(lr->translation_error_mm),
                      v.fine.status,
                      v.fine.message,
                      v.fine.iteration_cap_hit ? "true" : "false",
                      num(v.fine.inlier_rms_mm),
                      std::to_string(r.views[left ? 0 : 2].depth_frame_id),
                      num(v.pre_rotation_deg),
                      std::to_string(v.keypoints_source),
                      std::to_string(v.keypoints_target),
                      v.coarse.reason,
                      std::to_string(v.coarse.iterations),
                      num(v.coarse.time_ms),
                      v.coarse_accepted ? "true" : "false",
                      num(v.time_ms),
                      opt(lr->pre_rotation_error_deg),
                      opt(lr->pre_translation_error_mm),
                      opt(lr->coarse_rotation_error_deg),
                      opt(lr->coarse_translation_error_mm)});
    io::write_transform_txt(out / (left ? "T_frontal_left.txt" : "T_frontal_right.txt"),
                            v.T_frontal_lateral);
  }
  reports::write_csv(out / "registration.csv", t);
  io::write_ply(out / "model.ply", as_mesh(r.model));
  if (a.save_clouds) {
    fs::create_directories(out / "clouds");
    for (const io::View v : io::kViews) {
      const auto& view = r.views[static_cast<std::size_t>(v)];
      io::write_ply(out / "clouds" / (std::string("rPC_") + io::view_letter(v) + ".ply"),
                    as_mesh(view.rpc));
      io::write_ply(out / "clouds" / (std::string("wPC_") + io::view_letter(v) + ".ply"),
                    as_mesh(view.wpc));
    }
  }
  fmt::print("{} {} {} ({}): {}{}\n", a.patient, sc.name, method, a.profile, r.status,
             r.message.empty() ? "" : ": " + r.message);
  if (!r.notes.empty()) fmt::print("  note: {}\n", r.notes);
  fmt::print(
      "  frames L {} F {} R {}; model {} points; times (ms): poses {:.0f}, segmentation {:.0f}, "
      "clouds {:.0f}, "
      "registration {:.0f}, model {:.0f}\n",
      r.views[0].depth_frame_id, r.views[1].depth_frame_id, r.views[2].depth_frame_id,
      r.model.size(), r.time_poses_ms, r.time_segmentation_ms, r.time_clouds_ms,
      r.time_registration_ms, r.time_model_ms);
  for (const auto* lr : {&r.left, &r.right}) {
    const auto& f = lr->registration.fine;
    fmt::print("  {}: {} after {} iterations ({:.0f} ms), inlier RMS {:.2f} mm{}{}\n",
               lr == &r.left ? "L" : "R", f.reason, f.iterations, f.time_ms, f.inlier_rms_mm,
               lr->rotation_error_deg
                   ? fmt::format("; error {:.2f}° {:.1f} mm (after pre-alignment {:.1f}° {:.0f} "
                                 "mm, coarse {:.1f}° {:.0f} mm)",
                                 *lr->rotation_error_deg, *lr->translation_error_mm,
                                 *lr->pre_rotation_error_deg, *lr->pre_translation_error_mm,
                                 *lr->coarse_rotation_error_deg, *lr->coarse_translation_error_mm)
                   : "",
               f.identity_flag ? " [identity result]" : "");
  }
  // Against the reference scan, when the dataset has one (aligned to the frontal view when it has
  // no transform).
  // The model starts with wPC_F: its share also aligns a reference that has no transform, for
  // the model and its mesh alike (made once: without the transform it is the alignment).
  std::optional<model::FrontalShare> share;
  if (ref && r.model.size() > 0)
    share = model::share_frontal(*ref, r.views[1].wpc, r.views[1].depth_frame_id);
  if (share && share->failed()) {
    fmt::print("  {}: no distances to the reference\n", share->failure);
  } else if (share) {
    const eval::Comparison c =
        model::compare_with_reference(*ref, r.model, r.views[1].depth_frame_id, &*share);
    if (ref->aligned()) {
      fmt::print(
          "  reference aligned to the frontal view (no T_frontal_reference.txt): median "
          "distance after ICP {:.2f} mm\n",
          share->alignment_median_mm);
    }
    reports::CsvTable m;
    m.header = {"mean_ref_to_model_mm", "mean_model_to_ref_mm", "hausdorff_ref_to_model_mm",
                "hausdorff_model_to_ref_mm", "hausdorff_mm"};
    m.rows.push_back({num(c.reference_to_model.stats.mean), num(c.model_to_reference.stats.mean),
                      num(c.reference_to_model.stats.max), num(c.model_to_reference.stats.max),
                      num(c.hausdorff_mm)});
    reports::write_csv(out / "model_metrics.csv", m);
    fmt::print(
        "  model vs reference: mean {:.2f} mm (reference to model), {:.2f} mm (model to "
        "reference); Hausdorff {:.1f} mm\n",
        c.reference_to_model.stats.mean, c.model_to_reference.stats.mean, c.hausdorff_mm);
  }
  if (a.mesh && r.model.size() > 0) {
    surface::SurfaceStats st;
    const io::Mesh mesh = surface::reconstruct_surface(r.model.points, a.mesh_options, &st);
    io::write_ply(out / "model_mesh.ply", mesh);
    fmt::print(
        "  mesh: {} triangles on {} of {} points, {:.0f} cm², {} holes ({:.1f} cm²), {:.0f} ms\n",
        st.triangles, st.thinned_points, st.input_points, st.area_mm2 / 100.0, st.holes,
        st.hole_area_mm2 / 100.0, st.time_ms);
    if (share && !share->failed()) {
      const eval::Comparison c =
          model::compare_mesh_with_reference(*ref, mesh, r.views[1].depth_frame_id, &*share);
      fmt::print(
          "  mesh vs reference: mean {:.2f} mm (reference to mesh), {:.2f} mm (mesh to reference; "
          "{:.2f} mm inside the footprint)\n",
          c.reference_to_model.stats.mean, c.model_to_reference.stats.mean,
          c.model_to_reference_inside ? c.model_to_reference_inside->mean : 0.0);
    }
  }
  fmt::print("wrote {}/{{model.ply,{}registration.csv,T_frontal_left.txt,T_frontal_right.txt}}\n",
             out.string(), a.mesh ? "model_mesh.ply," : "");
  return r.status == "ok" ? 0 : 1;
}

int run_reconstruct(const ReconstructArgs& a) {
  const auto t0 = std::chrono::steady_clock::now();
  const scenarios::Scenario sc = scenarios::load_scenario(scenarios::scenario_file(
      a.scenario,
      a.scenario_dir.empty() ? scenarios::default_scenario_dir() : fs::path(a.scenario_dir)));
  const reg::MethodConfig config = method_config(a.profile, a.params);
  require_params_taken(a.methods, config);
  std::vector<std::unique_ptr<reg::Method>> methods;
  for (const auto& m : a.methods)
    methods.push_back(reg::make_method(m, config_for(m, config)));  // all checked before any work
  const io::Patient patient = io::Patient::open(a.dataset, a.patient);
  const model::ReconstructOptions options =
      a.stages.empty() ? model::ReconstructOptions{} : model::load_stages_file(a.stages);
  // Poses, segmentation and clouds once; registration and model once per method.
  const model::Reconstruction views = model::prepare_views(patient, sc, options);
  const std::optional<model::ReferenceScan> ref = model::load_reference(patient);  // once
  // The methods register the same views side by side, one per core (each with its share of the
  // cores for OpenMP); their outputs are written afterwards, in the order given.
  std::vector<model::Reconstruction> results(methods.size());
  std::vector<std::string> errors(methods.size());
  // The coarse start is the methods' common part: once, when more than one method runs.
  std::optional<model::RegistrationStart> start;
  if (methods.size() > 1 && views.status == "ok") {
    try {
      start = model::start_registration(views, options);
    } catch (const std::exception&) {
      start.reset();  // each method then starts on its own, and reports its own error
    }
  }
  const int procs = omp_get_num_procs();
  const int workers = std::max(1, std::min<int>(procs, static_cast<int>(methods.size())));
  std::atomic<std::size_t> next{0};
  std::vector<std::thread> pool;
  for (int w = 0; w < workers; ++w) {
    pool.emplace_back([&] {
      omp_set_num_threads(std::max(1, procs / workers));
      for (std::size_t i = next++; i < methods.size(); i = next++) {
        try {
          results[i] = model::register_and_merge(patient, views, *methods[i], options,
                                                 start ? &*start : nullptr);
        } catch (const std::exception& e) {
          errors[i] = e.what();
        }
      }
    });
  }
  for (auto& t : pool) t.join();
  int status = 0;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    if (!errors[i].empty()) throw std::runtime_error(a.methods[i] + ": " + errors[i]);
    const fs::path out = methods.size() == 1 ? fs::path(a.out) : fs::path(a.out) / a.methods[i];
    status = std::max(status, write_outputs(a, a.methods[i], sc, ref, results[i], out));
  }
  if (methods.size() > 1) {
    fmt::print("{} methods in {:.1f} s\n", methods.size(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  return status;
}

}  // namespace

Runner add_reconstruct_command(CLI::App& app) {
  auto a = std::make_shared<ReconstructArgs>();
  auto* cmd =
      app.add_subcommand("reconstruct",
                         "Reconstruct one patient's torso model under a scenario (S1-S4) with a "
                         "fine-registration method (thesis §4.2-4.5)");
  cmd->add_option("--dataset", a->dataset, "dataset folder")->required();
  cmd->add_option("--patient", a->patient, "patient id")->required();
  cmd->add_option("--scenario", a->scenario,
                  "scenario name (S1..S4, from the scenarios folder) or a YAML file")
      ->capture_default_str();
  cmd->add_option("--scenario-dir", a->scenario_dir,
                  "folder of the scenario files (default: the repository's scenarios/)");
  add_method_options(cmd, a->methods, a->profile, a->params,
                     "registration method (see `torsobench methods`); repeat it to register the "
                     "same clouds with several, each into OUT/<method>/",
                     false);
  cmd->add_option("--out", a->out, "output folder (created)")->required();
  cmd->add_flag("--mesh", a->mesh,
                "also mesh the model (CGAL's advancing front on a 3 mm voxel grid) into "
                "model_mesh.ply, and measure the mesh against the reference");
  cmd->add_option("--mesh-voxel-mm", a->mesh_options.voxel_mm,
                  "--mesh: the model thinned to one point per voxel of this side")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_option("--mesh-smooth-neighbors", a->mesh_options.smooth_neighbors,
                  "--mesh: jet smoothing over this many nearest neighbours (0: off)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--mesh-max-perimeter-mm", a->mesh_options.max_perimeter_mm,
                  "--mesh: no triangle longer round than this (gaps wider stay open)")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--save-clouds", a->save_clouds,
                "also write the per-view clouds (clouds/rPC_*.ply, clouds/wPC_*.ply)");
  add_stages_option(cmd, a->stages, "the stages' parameters");
  return [a] { return run_reconstruct(*a); };
}

}  // namespace tb::app
