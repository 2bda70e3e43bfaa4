#pragma once

// The vertical cut of wPC_L / wPC_R (thesis §4.3.4.1), the one segmentation step done in 3D:
// after a lateral view is transformed into the frontal view's frame, the points beyond the
// frontal cloud's mean x, on the side away from that lateral view, are removed.

#include <Eigen/Core>
#include <vector>

namespace tb::seg {

// The mean x of a cloud (the frontal wPC): the cut's position.
double mean_x(const std::vector<Eigen::Vector3f>& points);

// keep[i] for each point of a transformed lateral cloud: true when the point lies on the side of
// x_limit where the cloud's own mean x lies (the side that view sees).
std::vector<bool> vertical_cut(const std::vector<Eigen::Vector3f>& lateral_points, double x_limit);

}  // namespace tb::seg
