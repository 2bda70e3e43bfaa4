#pragma once

// Colour differences (issue #21's colour score): 8-bit sRGB to CIELAB (D65 white) and the
// CIEDE2000 colour difference (Sharma, Wu and Dalal 2005, whose published test pairs the tests
// reproduce).

#include <Eigen/Core>
#include <array>
#include <cstdint>

namespace tb::eval {

using Rgb8 = std::array<std::uint8_t, 3>;

// CIELAB (L*, a*, b*) of an 8-bit sRGB colour (IEC 61966-2-1 transfer curve, D65 white).
Eigen::Vector3d srgb_to_lab(const Rgb8& rgb);

// ΔE00 between two CIELAB colours (kL = kC = kH = 1).
double ciede2000(const Eigen::Vector3d& lab1, const Eigen::Vector3d& lab2);

}  // namespace tb::eval
