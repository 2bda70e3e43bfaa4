#include "pipeline/cloud/color_transfer.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace tb::cloud {
namespace {

// Reinhard et al. 2001: RGB to LMS, and the decorrelating transform of log LMS.
const Eigen::Matrix3d& rgb_to_lms() {
  static const Eigen::Matrix3d m =
      (Eigen::Matrix3d() << 0.3811, 0.5783, 0.0402, 0.1967, 0.7244, 0.0782, 0.0241, 0.1288, 0.8444)
          .finished();
  return m;
}

const Eigen::Matrix3d& lms_to_lab() {
  static const Eigen::Matrix3d m =
      (Eigen::Vector3d(1.0 / std::sqrt(3.0), 1.0 / std::sqrt(6.0), 1.0 / std::sqrt(2.0))
           .asDiagonal() *
       (Eigen::Matrix3d() << 1, 1, 1, 1, 1, -2, 1, -1, 0).finished());
  return m;
}

}  // namespace

Eigen::Vector3d to_lab_reinhard(const Rgb8& rgb) {
  Eigen::Vector3d c;
  for (int k = 0; k < 3; ++k) c[k] = std::max(0.5, static_cast<double>(rgb[k])) / 255.0;
  const Eigen::Vector3d lms = rgb_to_lms() * c;
  return lms_to_lab() * lms.array().log10().matrix();
}

Rgb8 from_lab_reinhard(const Eigen::Vector3d& lab) {
  static const Eigen::Matrix3d back = (lms_to_lab().inverse());
  static const Eigen::Matrix3d lms_rgb = rgb_to_lms().inverse();
  const Eigen::Vector3d log_lms = back * lab;
  const Eigen::Vector3d lms = (log_lms.array() * std::log(10.0)).exp().matrix();
  const Eigen::Vector3d c = lms_rgb * lms;
  Rgb8 out;
  for (int k = 0; k < 3; ++k)
    out[static_cast<std::size_t>(k)] =
        static_cast<std::uint8_t>(std::clamp(std::lround(c[k] * 255.0), 0L, 255L));
  return out;
}

ColorStats color_stats(const std::vector<Rgb8>& colors) {
  if (colors.empty()) throw std::invalid_argument("color_stats: no colours");
  ColorStats s;
  s.count = colors.size();
  Eigen::Vector3d sq = Eigen::Vector3d::Zero();
  for (const auto& c : colors) {
    const Eigen::Vector3d lab = to_lab_reinhard(c);
    s.mean += lab;
    sq += lab.cwiseProduct(lab);
  }
  const double n = static_cast<double>(colors.size());
  s.mean /= n;
  s.stddev = (sq / n - s.mean.cwiseProduct(s.mean)).cwiseMax(0.0).cwiseSqrt();
  return s;
}

void transfer_colors(std::vector<Rgb8>& colors, const ColorStats& source,
                     const ColorStats& target) {
  Eigen::Vector3d scale;
  for (int k = 0; k < 3; ++k)
    scale[k] = source.stddev[k] > 1e-12 ? target.stddev[k] / source.stddev[k] : 1.0;
  for (auto& c : colors) {
    const Eigen::Vector3d lab = to_lab_reinhard(c);
    c = from_lab_reinhard(scale.cwiseProduct(lab - source.mean) + target.mean);
  }
}

}  // namespace tb::cloud
