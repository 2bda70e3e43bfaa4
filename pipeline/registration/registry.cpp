#include <algorithm>
#include <stdexcept>

#include "pipeline/io/errors.hpp"
#include "pipeline/registration/core/yaml_methods.hpp"
#include "pipeline/registration/method.hpp"

namespace tb::reg {
namespace fs = std::filesystem;

#define TB_METHOD(name) MethodInfo make_info_##name();
#include "pipeline/registration/methods.def"
#undef TB_METHOD

const std::vector<MethodInfo>& registered_methods() {
  static const std::vector<MethodInfo> all = [] {
    std::vector<MethodInfo> m = {
#define TB_METHOD(name) make_info_##name(),
#include "pipeline/registration/methods.def"
#undef TB_METHOD
    };
    const fs::path dir = default_method_dir();
    for (MethodInfo& y : load_yaml_methods(dir)) {
      for (const auto& c : m) {
        if (c.name == y.name) {
          throw io::DatasetError(dir / (y.name + ".yaml"),
                                 "name: '" + y.name + "' is already a method's name");
        }
      }
      m.push_back(std::move(y));
    }
    return m;
  }();
  return all;
}

const MethodInfo& method_info(const std::string& name) {
  for (const auto& m : registered_methods()) {
    if (m.name == name) return m;
  }
  std::string names;
  for (const auto& m : registered_methods()) names += (names.empty() ? "" : ", ") + m.name;
  throw std::invalid_argument("unknown method '" + name + "' (known: " + names + ")");
}

std::unique_ptr<Method> make_method(const std::string& name, const MethodConfig& config) {
  const MethodInfo& info = method_info(name);
  return info.make(Params(info.params, config));
}

Params::Params(const std::vector<ParamSpec>& specs, const MethodConfig& config) {
  if (config.profile != "default" && config.profile != "thesis") {
    throw std::invalid_argument("unknown profile '" + config.profile +
                                "' (known: default, thesis)");
  }
  for (const auto& s : specs)
    values_[s.name] = config.profile == "thesis" ? s.thesis_value : s.default_value;
  for (const auto& [key, value] : config.overrides) {
    const auto it =
        std::find_if(specs.begin(), specs.end(), [&](const ParamSpec& s) { return s.name == key; });
    if (it == specs.end()) {
      std::string names;
      for (const auto& s : specs) names += (names.empty() ? "" : ", ") + s.name;
      throw std::invalid_argument("unknown parameter '" + key + "' (this method takes: " + names +
                                  ")");
    }
    if (!(value >= it->min && value <= it->max)) {
      throw std::invalid_argument("parameter '" + key + "' = " + std::to_string(value) +
                                  " is outside [" + std::to_string(it->min) + ", " +
                                  std::to_string(it->max) + "]");
    }
    values_[key] = value;
  }
}

double Params::get(const std::string& name) const {
  const auto it = values_.find(name);
  if (it == values_.end()) throw std::invalid_argument("no parameter '" + name + "'");
  return it->second;
}

std::vector<ParamSpec> common_params() {
  // default: bounded and fast. thesis: the thesis's stop criteria (§4.5: transformation epsilon
  // 1e-25, Euclidean fitness epsilon 1e-9, 1,000,000 iterations); what it does not state keeps
  // PCL's own defaults (every point matched: no correspondence limit), under a wall-clock cap.
  return {
      {"max_iterations", "", "iteration cap", 200, 1e6, 1, 1e7},
      {"transformation_epsilon_mm2", "mm²",
       "stop when the last step's squared translation is below this (and its rotation below "
       "rotation_epsilon_deg)",
       1e-4, 1e-25, 0, 1e6},
      {"rotation_epsilon_deg", "deg",
       "rotation of the last step below which the transform test may stop (PCL takes its cosine; "
       "set explicitly, see PCL_NOTES)",
       1e-3, 1e-10, 0, 10},
      {"fitness_epsilon", "",
       "stop when the mean squared error drops by less than this fraction in one iteration (PCL's "
       "Euclidean fitness epsilon, relative; 0: off)",
       0, 1e-9, 0, 1},
      {"cost_window", "",
       "iterations over which the pairs' mean squared distance must improve (the core's `cost` "
       "stop)",
       10, 10, 1, 1000},
      {"cost_relative_change", "",
       "stop (reason `cost`) when the best mean squared distance of the last cost_window "
       "iterations is not lower than the best before them by this fraction (0: off; on by "
       "default for the point-to-plane methods only, never in the thesis profile)",
       0, 0, 0, 1},
      {"max_correspondence_mm", "mm", "pairs farther apart than this are not matched", 20, 1e100,
       0.1, 1e300},
      {"time_cap_s", "s", "wall-clock cap per registration: the run stops and is marked time_cap",
       30, 60, 0.01, 1e6},
      {"source_stride", "",
       "every n-th source point takes part (the target is whole); the scores use every point", 3, 1,
       1, 100},
      {"nanoflann_search", "0/1",
       "1: the neighbour queries (pairs, normals, GICP covariances) run on nanoflann; 0: on PCL's "
       "FLANN tree, which opens an OpenMP region per query. Both are exact",
       1, 0, 0, 1},
  };
}

}  // namespace tb::reg
