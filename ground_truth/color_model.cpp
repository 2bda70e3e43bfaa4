#include "ground_truth/color_model.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace tb::gt {

cv::Mat shade_color(const RenderOutput& seen, const Eigen::Vector3d& light, double ambient,
                    const ColorParams& p, Rng& rng) {
  cv::Mat img(seen.height, seen.width, CV_8UC3, cv::Scalar(0, 0, 0));
  const Eigen::Vector3f l = light.normalized().cast<float>();
  // The parameters, and the generator's state, in locals, and the buffers as raw pointers: the
  // byte stores into the image may alias anything, and would otherwise reload every field of
  // `p` for every channel and store the state back on every draw.
  Rng r = rng;
  const bool shading = p.shading, noisy = p.noise;
  const double exposure = p.exposure, sigma = p.noise_sigma;
  const float* Z = seen.z.data();
  const Eigen::Vector3f* N = seen.normal.data();
  const std::array<std::uint8_t, 3>* Al = seen.albedo.data();
  for (int v = 0; v < seen.height; ++v) {
    std::uint8_t* row = img.ptr<std::uint8_t>(v);
    const std::size_t k0 = seen.index(0, v);
    for (int u = 0; u < seen.width; ++u) {
      const std::size_t k = k0 + static_cast<std::size_t>(u);
      if (Z[k] <= 0.0f) continue;
      double s = exposure;
      if (shading) s *= ambient + (1.0 - ambient) * std::max(0.0f, N[k].dot(l));
      const std::array<std::uint8_t, 3> a = Al[k];
      float noise[3] = {0.0f, 0.0f, 0.0f};
      if (noisy) r.fast_normal3(noise);
      std::uint8_t bgr[3];
      for (int c = 0; c < 3; ++c) {
        double value = a[static_cast<std::size_t>(c)] * s;
        if (noisy) value += noise[c] * sigma;
        bgr[2 - c] = static_cast<std::uint8_t>(
            std::clamp(static_cast<int>(value + 0.5), 0, 255));  // RGB -> BGR
      }
      std::uint8_t* px = row + 3 * u;
      px[0] = bgr[0];
      px[1] = bgr[1];
      px[2] = bgr[2];
    }
  }
  rng = r;
  if (p.blur && p.blur_sigma_px > 0) cv::GaussianBlur(img, img, cv::Size(3, 3), p.blur_sigma_px);
  return img;
}

}  // namespace tb::gt
