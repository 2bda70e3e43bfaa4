#pragma once

// What a scenario (thesis table 5.3) asks of the pipeline: where poses and segmentation come
// from, and which 3D data generation steps (§4.4) run on the whole-view clouds wPC and on the
// registration clouds rPC. scenarios/scenario.hpp reads it from S*.yaml.

#include <string>

namespace tb::model {

enum class Source { Manual, Automatic };

struct CloudSteps {
  bool bilateral = false;
  bool closing = false;
  bool grabcut = false;
  bool outlier_removal = false;
};

struct Scenario {
  std::string name;
  std::string description;
  Source poses = Source::Automatic;
  Source segmentation = Source::Automatic;
  CloudSteps wpc, rpc;
  // The model's colours corrected with the HD photos (docs/color.md): the previous framework's
  // colour transfer, eq. 3.1, and the closest-point fill of the points no view coloured.
  bool color_transfer = false;
  // With it, first the previous framework's closest-point and spherical interpolation of the
  // lateral views' colours from the frontal one's, about the nipples of breasts.yaml.
  bool color_interpolation = false;
};

}  // namespace tb::model
