#pragma once

// Methods as data: a registration method declared in YAML, one file per method in the methods
// folder (pipeline/registration/methods/<NAME>.yaml beside the C++ methods), built on the core
// (icp_core.hpp). docs/adding_a_method.md has a worked example.

#include <filesystem>
#include <vector>

#include "pipeline/registration/method.hpp"

namespace tb::reg {

// TORSOBENCH_METHOD_DIR when set, else the source tree's pipeline/registration/methods.
std::filesystem::path default_method_dir();

// Every <NAME>.yaml in `dir`, in name order. Throws io::DatasetError naming the file and the key
// for an unknown key, an unknown choice, a parameter out of its bounds or a name that is not the
// file's.
std::vector<MethodInfo> load_yaml_methods(const std::filesystem::path& dir);

// The core's parameters with their defaults (both profiles), as a YAML method starts from.
std::vector<ParamSpec> core_params();

}  // namespace tb::reg
