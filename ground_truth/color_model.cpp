#include "ground_truth/color_model.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace tb::gt {

cv::Mat shade_color(const RenderOutput& seen, const Eigen::Vector3d& light, double ambient,
                    const ColorParams& p, Rng& rng) {
  cv::Mat img(seen.height, seen.width, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Vector3f l = light.normalized().cast<float>();
  for (int v = 0; v < seen.height; ++v) {
    auto* row = img.ptr<cv::Vec3b>(v);
    for (int u = 0; u < seen.width; ++u) {
      const std::size_t k = seen.index(u, v);
      if (seen.z[k] <= 0.0f) continue;
      double s = p.exposure;
      if (p.shading) s *= ambient + (1.0 - ambient) * std::max(0.0f, seen.normal[k].dot(l));
      const auto& a = seen.albedo[k];
      float noise[3] = {0.0f, 0.0f, 0.0f};
      if (p.noise) rng.fast_normal3(noise);
      for (int c = 0; c < 3; ++c) {
        double value = a[static_cast<std::size_t>(c)] * s;
        if (p.noise) value += noise[c] * p.noise_sigma;
        row[u][2 - c] = static_cast<std::uint8_t>(std::clamp(static_cast<int>(value + 0.5), 0, 255));  // RGB -> BGR
      }
    }
  }
  if (p.blur && p.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(3, 3), p.blur_sigma_px);
  return img;
}

}  // namespace tb::gt
