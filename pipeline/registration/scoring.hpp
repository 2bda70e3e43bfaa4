#pragma once

// The scores every method's result carries, computed the same way for all of them (the PCL
// methods and the core's): fitness, the mean squared nearest-neighbour distance of every source
// point under the result's transform within `max_correspondence_mm` (mm²), and the inlier RMS.

#include "pipeline/cloud/point_cloud.hpp"
#include "pipeline/registration/result.hpp"

namespace tb::reg {

void score_result(const cloud::ViewCloud& source, const cloud::ViewCloud& target,
                  double max_correspondence_mm, RegistrationResult& result);

}  // namespace tb::reg
