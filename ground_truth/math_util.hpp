#pragma once

#include <algorithm>

namespace tb::gt {

inline constexpr double kPi = 3.14159265358979323846;

// Hermite step from 0 at e0 to 1 at e1.
inline double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

}  // namespace tb::gt
