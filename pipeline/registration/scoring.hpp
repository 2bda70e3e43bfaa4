#pragma once

// The scores of a registration, computed by the stage that calls a method (register_lateral),
// the same way for every method, PCL's and the core's: fitness, the mean squared
// nearest-neighbour distance of every source point under the result's transform within
// kScoreDistanceMm (mm²), and the inlier RMS. A method's own time does not include them.

#include "pipeline/cloud/point_cloud.hpp"
#include "pipeline/registration/result.hpp"

namespace tb::reg {

// One stated distance for every method's scores, whatever its own correspondence limit.
inline constexpr double kScoreDistanceMm = 20.0;

void score_result(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                  double max_correspondence_mm, RegistrationResult& result);

}  // namespace tb::reg
