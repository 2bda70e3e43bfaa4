#pragma once

// ground_truth/landmarks.yaml (optional): corresponding points on the reference scan and on one
// frontal depth frame, for a reference without T_frontal_reference.txt. When given, they place
// the reference coarsely (a least-squares rigid fit, Umeyama 1991) before the ICP, instead of
// the principal axes: for scans whose shape misleads those (arms and head kept, a short torso).
//
//   frame: 412                    # the depth frame the pixels are on (default: the manual
//                                 # frontal pick of annotations/poses.yaml)
//   reference:                    # points of the scan, in its own frame and units (mm)
//     sternal_notch: [12.5, -310.0, 80.2]
//     left_nipple: [95.0, -120.4, 140.0]
//   frontal:                      # pixels of that depth frame: [column, row]
//     sternal_notch: [322, 118]
//     left_nipple: [360, 221]
//
// Names pair the two maps; at least three in both, not on one line.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace tb::io {

struct Landmarks {
  std::optional<std::int64_t> frame;
  std::vector<std::string> names;          // those in both maps, in the reference map's order
  std::vector<Eigen::Vector3d> reference;  // per name: the scan's point (mm)
  std::vector<Eigen::Vector2d> pixels;     // per name: (column, row)
};

// Throws DatasetError naming the file and the landmark on: a missing map, a value that is not a
// list of 3 (reference) or 2 (frontal) finite numbers, fewer than 3 shared names, or shared
// reference points within 5 mm of one line (no rotation follows from them).
Landmarks read_landmarks(const std::filesystem::path& file);

}  // namespace tb::io
