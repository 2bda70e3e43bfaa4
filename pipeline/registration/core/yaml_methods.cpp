#include "pipeline/registration/core/yaml_methods.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "pipeline/io/errors.hpp"
#include "pipeline/io/yaml_util.hpp"
#include "pipeline/registration/core/icp_core.hpp"

namespace tb::reg {
namespace fs = std::filesystem;

namespace {

core::ChainParams chain_params(const Params& p) {
  core::ChainParams c;
  c.max_correspondence_mm = p.get("max_correspondence_mm");
  c.max_correspondence_start_mm = p.get("max_correspondence_start_mm");
  c.correspondence_decay = p.get("correspondence_decay");
  c.max_step_rotation_deg = p.get("max_step_rotation_deg");
  c.trim_fraction = p.get("trim_fraction");
  c.normal_max_angle_deg = p.get("normal_max_angle_deg");
  c.kernel_scale_mm = p.get("kernel_scale_mm");
  c.max_iterations = static_cast<int>(p.get("max_iterations"));
  c.step_translation_mm = p.get("step_translation_mm");
  c.step_rotation_deg = p.get("step_rotation_deg");
  c.cost_window = static_cast<int>(p.get("cost_window"));
  c.cost_relative_change = p.get("cost_relative_change");
  c.cost_max_pairs_changed = p.get("cost_max_pairs_changed");
  c.time_cap_s = p.get("time_cap_s");
  c.source_stride = static_cast<int>(p.get("source_stride"));
  c.normal_k = static_cast<int>(p.get("normal_k"));
  c.covariance_epsilon = p.get("covariance_epsilon");
  c.projective_window_px = static_cast<int>(p.get("projective_window_px"));
  c.kd_tree_iterations = static_cast<int>(p.get("kd_tree_iterations"));
  c.grid_normal_radius_px = static_cast<int>(p.get("grid_normal_radius_px"));
  c.plane_at_centroid = p.get("plane_at_centroid") > 0.5;
  return c;
}

class CoreMethod : public Method {
 public:
  CoreMethod(core::ChainSpec spec, core::ChainParams params) : spec_(spec), params_(params) {}
  RegistrationResult align(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                           const Eigen::Matrix4d& T_init) const override {
    const auto t0 = std::chrono::steady_clock::now();
    RegistrationResult r = core::align(spec_, params_, source, target, T_init);
    r.time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return r;
  }

 private:
  core::ChainSpec spec_;
  core::ChainParams params_;
};

}  // namespace

fs::path default_method_dir() {
  if (const char* env = std::getenv("TORSOBENCH_METHOD_DIR")) return env;
  return TORSOBENCH_METHOD_DIR;
}

std::vector<ParamSpec> core_params() {
  const core::ChainParams d;
  return {
      {"max_iterations", "", "iteration cap", static_cast<double>(d.max_iterations),
       static_cast<double>(d.max_iterations), 1, 1e7},
      {"max_correspondence_mm", "mm", "rejector: pairs farther apart than this are dropped",
       d.max_correspondence_mm, d.max_correspondence_mm, 0.1, 1e6},
      {"max_correspondence_start_mm", "mm",
       "the first iteration's correspondence limit, shrunk by correspondence_decay each "
       "iteration down to max_correspondence_mm (0 or below it: the limit is fixed)",
       d.max_correspondence_start_mm, d.max_correspondence_start_mm, 0, 1e6},
      {"correspondence_decay", "", "the factor the limit shrinks by each iteration",
       d.correspondence_decay, d.correspondence_decay, 0.05, 1},
      {"max_step_rotation_deg", "deg",
       "a step that turns more than this is shortened to it, its direction kept (0: off)",
       d.max_step_rotation_deg, d.max_step_rotation_deg, 0, 180},
      {"trim_fraction", "", "rejector: keep this share of the nearest pairs (1: all)",
       d.trim_fraction, d.trim_fraction, 0.05, 1},
      {"normal_max_angle_deg", "deg",
       "rejector: drop pairs whose normals are further apart than this (0: off)",
       d.normal_max_angle_deg, d.normal_max_angle_deg, 0, 180},
      {"kernel_scale_mm", "mm",
       "the robust kernel's scale; 0: the kernel's constant x 1.4826 x the MAD of the residuals",
       d.kernel_scale_mm, d.kernel_scale_mm, 0, 1e6},
      {"step_translation_mm", "mm",
       "stop when a step moves less than this (and turns less than "
       "step_rotation_deg)",
       d.step_translation_mm, d.step_translation_mm, 0, 1e3},
      {"step_rotation_deg", "deg", "the step's rotation limit of the same test",
       d.step_rotation_deg, d.step_rotation_deg, 0, 10},
      {"cost_window", "", "iterations over which the cost's change is measured",
       static_cast<double>(d.cost_window), static_cast<double>(d.cost_window), 1, 100},
      {"cost_relative_change", "",
       "stop when the best robust cost of the last cost_window iterations is not lower than "
       "the best before them by this fraction (0: off)",
       d.cost_relative_change, d.cost_relative_change, 0, 1},
      {"cost_max_pairs_changed", "",
       "the cost stop counts only iterations whose pairs changed by at most this fraction "
       "since the one before (1: every iteration)",
       d.cost_max_pairs_changed, d.cost_max_pairs_changed, 0, 1},
      {"time_cap_s", "s", "wall-clock cap per registration, checked every iteration", d.time_cap_s,
       d.time_cap_s, 0.01, 1e6},
      {"source_stride", "", "every n-th source point takes part; the scores use every point",
       static_cast<double>(d.source_stride), static_cast<double>(d.source_stride), 1, 100},
      {"normal_k", "", "neighbours of the PCA normals and GICP's covariances",
       static_cast<double>(d.normal_k), static_cast<double>(d.normal_k), 3, 500},
      {"covariance_epsilon", "", "GICP: the plane covariance's variance along the normal",
       d.covariance_epsilon, d.covariance_epsilon, 1e-9, 1},
      {"projective_window_px", "px",
       "projective association: the pair is the nearest target point within this many pixels "
       "of where the source point projects",
       static_cast<double>(d.projective_window_px), static_cast<double>(d.projective_window_px), 0,
       20},
      {"kd_tree_iterations", "",
       "projective association: this many first iterations pair on a k-d tree of the target "
       "instead (0: none)",
       static_cast<double>(d.kd_tree_iterations), static_cast<double>(d.kd_tree_iterations), 0,
       1e6},
      {"grid_normal_radius_px", "px",
       "> 0: the normals (and GICP's covariances) of a cloud that keeps its depth grid come from "
       "a PCA over the points within this many pixels (and 15 mm) of each point, all at once, "
       "instead of from normal_k nearest neighbours or pixel differences (0: off)",
       static_cast<double>(d.grid_normal_radius_px), static_cast<double>(d.grid_normal_radius_px),
       0, 10},
      {"plane_at_centroid", "0/1",
       "point_to_plane: 1 moves each sampled source point onto the plane fitted through its PCA "
       "neighbourhood and measures its residual to the plane fitted through the target point's, "
       "averaging out both views' noise (needs PCA normals: a k-d tree association or "
       "grid_normal_radius_px > 0)",
       d.plane_at_centroid ? 1.0 : 0.0, d.plane_at_centroid ? 1.0 : 0.0, 0, 1},
  };
}

std::vector<MethodInfo> load_yaml_methods(const fs::path& dir) {
  std::vector<fs::path> files;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  std::vector<MethodInfo> out;
  for (const fs::path& file : files) {
    const YAML::Node root = io::load_yaml_file(file);
    if (!root.IsMap()) throw io::DatasetError(file, "a method must be a YAML map");
    io::reject_unknown_keys(root,
                            {"name", "description", "residual", "kernel", "solver", "association",
                             "rejectors", "params"},
                            file);
    MethodInfo info;
    info.name = io::as_string(io::require_key(root, "name", file), "name", file);
    if (info.name != file.stem().string()) {
      throw io::DatasetError(
          file, "name: '" + info.name + "' is not the file's name '" + file.stem().string() + "'");
    }
    core::ChainSpec spec;
    try {
      spec.residual = core::residual_from(
          io::as_string(io::require_key(root, "residual", file), "residual", file));
      if (root["kernel"])
        spec.kernel = core::kernel_from(io::as_string(root["kernel"], "kernel", file));
      if (root["solver"])
        spec.solver = core::solver_from(io::as_string(root["solver"], "solver", file));
      if (root["association"]) {
        spec.association =
            core::association_from(io::as_string(root["association"], "association", file));
      }
    } catch (const std::invalid_argument& e) {
      throw io::DatasetError(file, e.what());
    }
    if (const YAML::Node rej = root["rejectors"]) {
      if (!rej.IsMap())
        throw io::DatasetError(file, "rejectors: must be a map, e.g. {mutual: true}");
      io::reject_unknown_keys(rej, {"mutual"}, file, "rejectors");
      if (rej["mutual"]) {
        const std::string m = io::as_string(rej["mutual"], "rejectors.mutual", file);
        if (m != "true" && m != "false")
          throw io::DatasetError(file, "rejectors.mutual: '" + m + "' is not true or false");
        spec.mutual = m == "true";
      }
    }
    info.params = core_params();
    if (const YAML::Node params = root["params"]) {
      if (!params.IsMap()) throw io::DatasetError(file, "params: must be a map NAME: NUMBER");
      for (const auto& kv : params) {
        const std::string key = kv.first.as<std::string>();
        auto it = std::find_if(info.params.begin(), info.params.end(),
                               [&](const ParamSpec& s) { return s.name == key; });
        if (it == info.params.end()) {
          std::string names;
          for (const auto& s : info.params) names += (names.empty() ? "" : ", ") + s.name;
          throw io::DatasetError(file,
                                 "params." + key + ": not a parameter (known: " + names + ")");
        }
        const double v = io::as_finite_double(kv.second, "params." + key, file);
        if (!(v >= it->min && v <= it->max)) {
          throw io::DatasetError(file, "params." + key + ": " + io::shortest(v) + " is outside [" +
                                           io::shortest(it->min) + ", " + io::shortest(it->max) +
                                           "]");
        }
        it->default_value = it->thesis_value = v;
      }
    }
    const auto param = [&](const char* name) {
      return std::find_if(info.params.begin(), info.params.end(),
                          [&](const ParamSpec& s) { return s.name == name; })
          ->default_value;
    };
    if (param("plane_at_centroid") > 0.5 && spec.residual != core::Residual::PointToPlane) {
      throw io::DatasetError(file, "params.plane_at_centroid: needs residual point_to_plane, not " +
                                       std::string(core::to_string(spec.residual)));
    }
    const std::string chain =
        std::string(core::to_string(spec.residual)) + " + " + core::to_string(spec.kernel) +
        " kernel, " + core::to_string(spec.solver) + (spec.mutual ? ", mutual pairs" : "") +
        (spec.association == core::Association::Projective ? ", projective association" : "");
    info.description =
        (root["description"] ? io::as_string(root["description"], "description", file) + "; "
                             : std::string()) +
        "core: " + chain + " (" + file.filename().string() + ")";
    info.definition = chain;
    for (const auto& s : info.params)
      info.definition += ";" + s.name + "=" + io::shortest(s.default_value);
    info.make = [spec](const Params& p) -> std::unique_ptr<Method> {
      return std::make_unique<CoreMethod>(spec, chain_params(p));
    };
    out.push_back(std::move(info));
  }
  return out;
}

}  // namespace tb::reg
