#pragma once

// The stalled-cost stop that the registration core and the PCL methods share (reason `cost`).

#include <algorithm>
#include <cstddef>
#include <vector>

namespace tb::reg {

// True when the best of the last `window` costs is not lower than the best before them by the
// fraction `relative`: a run that flickers between pair sets stops here instead of at its cap.
// Never with `relative` <= 0 or with no cost before the window.
inline bool cost_stalled(const std::vector<double>& costs, int window, double relative) {
  const auto w = static_cast<std::size_t>(std::max(1, window));
  if (!(relative > 0.0) || costs.size() <= w) return false;
  const auto split = costs.end() - static_cast<std::ptrdiff_t>(w);
  const double before = *std::min_element(costs.begin(), split);
  const double recent = *std::min_element(split, costs.end());
  return recent > before * (1.0 - relative);
}

}  // namespace tb::reg
