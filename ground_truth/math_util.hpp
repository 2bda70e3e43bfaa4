#pragma once

#include <algorithm>

namespace tb::gt {

inline constexpr double kPi = 3.14159265358979323846;

// Hermite step from 0 at e0 to 1 at e1.
inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// floor and ceil to int for finite values within int range. Without SSE4.1 (the baseline
// x86-64 target) std::floor(float) is a libm call; on the sensor model's per-pixel paths it
// took ~9 % of the time. These give the same integers.
inline int floor_int(float x) {
  const int i = static_cast<int>(x);  // truncates towards zero
  return i - (x < static_cast<float>(i));
}
inline int ceil_int(float x) {
  const int i = static_cast<int>(x);
  return i + (x > static_cast<float>(i));
}

}  // namespace tb::gt
