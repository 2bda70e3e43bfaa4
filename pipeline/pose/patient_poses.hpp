#pragma once

// Pairing and pose selection over one patient's recording: the stage the runner runs once per
// patient. Depth frames are decoded and measured in parallel (OpenMP), one pass over the files.

#include <array>
#include <cstdint>

#include "pipeline/io/patient.hpp"
#include "pipeline/pairing/pairing.hpp"
#include "pipeline/pose/pose_selection.hpp"

namespace tb::pose {

struct PatientPoses {
  pairing::Pairing pairing;
  std::vector<FrameMeasure> measures;        // one per pair, in order
  PoseSelection selection;                   // indices into pairing.pairs
  std::array<std::int64_t, 3> frame_ids{};   // selected depth frame ids (L, F, R), when ok
  std::array<std::size_t, 3> depth_index{};  // the same as indices into patient.depth_frames()
  double read_ms = 0.0;                      // fingerprinting and decoding the frames
  double select_ms = 0.0;  // measuring the frames and selecting (the algorithm itself)
};

// Throws io::DatasetError when a frame cannot be read (the runner makes that a failed row).
PatientPoses select_patient_poses(const io::Patient& patient, const PoseParams& pose,
                                  const pairing::PairingParams& pairing);

}  // namespace tb::pose
