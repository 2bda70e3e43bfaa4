#pragma once

// The registration seam (docs/adding_a_method.md): a method is built by name from the registry with
// its parameters, and aligns a source cloud to a target cloud from an initial guess.
//
// Adding a method: write one .cpp under methods/ that defines a `MethodInfo make_info_<name>()`
// (name, one-line description, its parameters, a factory) and add one line `TB_METHOD(<name>)` to
// methods.def.

#include <Eigen/Core>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "pipeline/cloud/point_cloud.hpp"
#include "pipeline/registration/result.hpp"

namespace tb::reg {

// A parameter that documents itself: name, meaning, unit, default per profile, bounds.
struct ParamSpec {
  std::string name;
  std::string unit;
  std::string meaning;
  double default_value = 0.0;  // the `default` profile
  double thesis_value = 0.0;   // the `thesis` profile
  double min = -1e300, max = 1e300;
};

// A profile plus explicit overrides, e.g. {"max_iterations": 2}.
struct MethodConfig {
  std::string profile = "default";  // default | thesis
  std::map<std::string, double> overrides;
};

// Resolved parameter values of one method.
class Params {
 public:
  Params(const std::vector<ParamSpec>& specs, const MethodConfig& config);  // validates
  double get(const std::string& name) const;
  const std::map<std::string, double>& values() const { return values_; }

 private:
  std::map<std::string, double> values_;
};

class Method {
 public:
  virtual ~Method() = default;
  // T_init: the initial T_target_source. Never throws on bad data: returns status failed.
  virtual RegistrationResult align(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                                   const Eigen::Matrix4d& T_init) const = 0;
};

struct MethodInfo {
  std::string name;
  std::string description;
  std::vector<ParamSpec> params;
  std::function<std::unique_ptr<Method>(const Params&)> make;
  // What defines it beyond its parameters (a YAML method's chain), for the configuration hash;
  // empty for a C++ method.
  std::string definition = {};
};

// Every registered method: the C++ ones in methods.def order, then the YAML ones of
// default_method_dir() (core/yaml_methods.hpp) in name order. A YAML file that does not load, or a
// name used twice, is an error naming the file.
const std::vector<MethodInfo>& registered_methods();
const MethodInfo& method_info(
    const std::string& name);  // throws std::invalid_argument listing the names
std::unique_ptr<Method> make_method(const std::string& name, const MethodConfig& config);

// The stop criteria and the correspondence limit every ICP-type method shares.
std::vector<ParamSpec> common_params();

}  // namespace tb::reg
