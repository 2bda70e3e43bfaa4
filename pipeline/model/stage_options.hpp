#pragma once

// Every parameter of the stages before and around fine registration (pairing, pose selection,
// segmentation, the 3D data generation filters, the pre-rotation and the coarse stage) under one
// YAML map, `stages:`, read the same way by `poses`, `segment`, `reconstruct` and `sweep`:
//
//   stages:
//     pose: {lateral_level: 0.72, left_view_side: depth_slope}
//     segmentation: {search_below_top_mm: 350, foreground: {central_component: true}}
//     coarse: {pre_rotation_deg: 25}
//
// A key names a field of ReconstructOptions by its path (stage_keys() lists them with their
// defaults and docs/stages.md explains them); a key left out keeps its default. An unknown key,
// a value of the wrong type, or a value the stage refuses is an error naming the file and the
// key. stages_text() is the canonical text the sweep's configuration hash covers.

#include <filesystem>
#include <string>
#include <vector>

#include "pipeline/model/reconstruct.hpp"

namespace YAML {
class Node;
}

namespace tb::model {

struct StageKey {
  std::string key;    // dotted path, e.g. "pose.lateral_level"
  std::string type;   // number | integer | bool | one of a|b|c | text
  std::string value;  // in the options it was read from
};

// Every key, in a fixed order, with its value in `options`.
std::vector<StageKey> stage_keys(const ReconstructOptions& options = ReconstructOptions{});

// Applies the `stages` map (the node under the `stages:` key) of `file` on top of `options`,
// then validates every stage. Throws io::DatasetError naming the file and the key.
void apply_stages(const YAML::Node& stages, const std::filesystem::path& file,
                  ReconstructOptions& options);

// A YAML file whose top level holds `stages:` (a sweep file, or a file of its own); other
// top-level keys are left to their readers. No `stages:` key: the defaults.
ReconstructOptions load_stages_file(const std::filesystem::path& file,
                                    const ReconstructOptions& base = ReconstructOptions{});

// A complete `stages:` map of every key's value, nested by the dotted paths (reads back to the
// same options).
std::string stages_yaml(const ReconstructOptions& options);

// "key=value;" for every key, in stage_keys() order.
std::string stages_text(const ReconstructOptions& options);

}  // namespace tb::model
