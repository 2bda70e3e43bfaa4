#pragma once

// A small, valid dataset in format v1 that the I/O tests and benchmarks write for themselves:
// an ellipsoid "torso" turning in front of a wall, seen by the default Kinect v1 calibration.
// It is deliberately simple and fast; it exercises every file kind. (Realistic patients come
// from ground_truth/synth.)

#include <cstdint>
#include <filesystem>
#include <string>

namespace tb::testing {

struct FixtureOptions {
  int patients = 2;
  int frames = 20;         // depth frames per patient (color has the same count)
  bool jpeg_color = true;  // color frames as JPEG (else PNG)
  std::uint64_t seed = 1;
  double depth_noise_mm = 1.5;  // Gaussian, before Kinect-style disparity quantisation
};

// Writes the dataset into `dir` (created) and returns the patient ids ("P001", ...).
void write_fixture_dataset(const std::filesystem::path& dir, const FixtureOptions& options = {});

inline std::string fixture_patient_id(int index) {
  std::string s = std::to_string(index + 1);
  return "P" + std::string(3 - std::min<std::size_t>(3, s.size()), '0') + s;
}

}  // namespace tb::testing
