#pragma once

// The previous framework's colour transfer (thesis §3, eq. 3.1): the statistics of the HD
// photos mapped onto the Kinect colours, per channel, f(x) = (σ_2D / σ_K) (x − μ_K) + μ_2D. The
// thesis does not name the colour space; eq. 3.1 is Reinhard et al.'s transfer ("Color Transfer
// between Images", 2001), whose space is lαβ (log LMS cone responses, decorrelated), and that is
// the one used here. In it a global exposure change of the camera is a constant shift of l, which
// the transfer undoes exactly.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace tb::cloud {

using Rgb8 = std::array<std::uint8_t, 3>;

// Reinhard's lαβ of an 8-bit RGB colour (channels below 0.5 / 255 count as 0.5 / 255: the log's
// domain), and back (rounded and clamped to 0..255).
Eigen::Vector3d to_lab_reinhard(const Rgb8& rgb);
Rgb8 from_lab_reinhard(const Eigen::Vector3d& lab);

struct ColorStats {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();    // per lαβ channel
  Eigen::Vector3d stddev = Eigen::Vector3d::Zero();  // population standard deviation
  std::size_t count = 0;
};

// The statistics of a set of colours. Throws std::invalid_argument when it is empty.
ColorStats color_stats(const std::vector<Rgb8>& colors);

// Eq. 3.1 on every colour, channel by channel in lαβ: from `source`'s statistics (the Kinect
// view's) to `target`'s (the HD photo's). A channel without spread in the source is shifted only.
void transfer_colors(std::vector<Rgb8>& colors, const ColorStats& source, const ColorStats& target);

}  // namespace tb::cloud
