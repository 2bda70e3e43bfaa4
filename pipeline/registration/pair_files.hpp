#pragma once

// A fine registration's inputs as files (`export-pairs` writes them, `bench-pairs` and `basins`
// read them; docs/registration_core.md, "Peer benchmark"): one folder per pair with source.ply
// (the lateral rPC), target.ply (the frontal half it faces), T_init.txt (the coarse stage's
// guess), T_true.txt (the true motion, when known) and pair.yaml (where it came from, and the
// clouds' depth grids when they have pixels).

#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/cloud/point_cloud.hpp"

namespace tb::reg {

struct RegistrationPair {
  std::string name;  // the folder's name
  cloud::ViewCloud source, target;
  Eigen::Matrix4d T_init = Eigen::Matrix4d::Identity();
  std::optional<Eigen::Matrix4d> T_true;
};

// A cloud as binary PLY; its pixels, when it has them, as the scalar `pixel` (exact in float).
void write_pair_cloud(const std::filesystem::path& file, const cloud::ViewCloud& c);
// A depth grid as pair.yaml's flow mapping {width, height, fx, fy, cx, cy}.
std::string pair_grid_yaml(const cloud::DepthGrid& g);

// Every pair folder (one with a pair.yaml) of `dir`, in name order. `option` names the flag in
// the errors: not a folder, no pair folders, or a file of a pair that does not load.
std::vector<RegistrationPair> read_pairs(const std::filesystem::path& dir,
                                         const std::string& option = "--pairs");

}  // namespace tb::reg
