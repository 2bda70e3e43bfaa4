#pragma once

// The Kinect v1 color camera: Lambertian shading of the albedo under a room light fixed in the
// world (so the shading on the body changes with yaw), sensor noise and the slight blur of
// Bayer demosaicing. Each effect can be switched off.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "ground_truth/render.hpp"
#include "ground_truth/rng.hpp"

namespace tb::gt {

struct ColorParams {
  bool shading = true;
  bool noise = true;
  double noise_sigma = 2.5;  // grey levels
  bool blur = true;
  double blur_sigma_px = 0.7;
  double exposure = 1.0;
};

// `seen`: the clean render from the color camera (background included); `light_dir_camera`:
// unit vector towards the light in the color camera's frame. Returns BGR CV_8UC3.
cv::Mat shade_color(const RenderOutput& seen, const Eigen::Vector3d& light_dir_camera,
                    double ambient, const ColorParams& params, Rng& rng);

}  // namespace tb::gt
