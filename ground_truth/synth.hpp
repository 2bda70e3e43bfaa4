#pragma once

// The synthetic patient generator: writes datasets in format v1 with exact ground truth.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "ground_truth/color_model.hpp"
#include "ground_truth/kinect_model.hpp"

namespace tb::gt {

struct StreamParams {
  double rate_hz = 15.0;
  double jitter_ms = 4.0;             // timestamp jitter (σ), each stream
  double color_offset_max_ms = 35.0;  // color stream start offset, uniform in ±this
  double drop_probability = 0.015;    // a frame never arrives
  double repeat_probability = 0.01;   // the driver hands over the previous image again
};

struct SynthOptions {
  bool jpeg_color = true;  // JPEG (quality below) or PNG color frames
  int jpeg_quality = 92;
  int png_compression = 1;  // depth and label PNGs: fast
  SensorParams sensor;
  ColorParams color;
  StreamParams streams;
};

struct PatientSpec {
  std::string id;
  std::string site;
  int depth_frames = 0;
  std::uint64_t seed = 1;       // the dataset seed
  int index = 0;                // patient index within the dataset (derives its random streams)
  bool diverse = false;         // the preset's Variation (variation.hpp)
  std::uint64_t seed_salt = 0;  // the preset's (the streams derive from seed ^ seed_salt)
  bool stress = false;          // the Variation is sample_stress_variation's
};

struct Preset {
  std::string name;
  int patients;
  int min_frames;
  int max_frames;
  std::string site;
  std::string id_prefix;
  std::string description;
  bool diverse = false;  // draws a Variation per patient (variation.hpp)
  // Mixed into the seed, so that a preset with the same distributions as another (dev and
  // diverse) never draws the same patients.
  std::uint64_t seed_salt = 0;
  // The stress preset's draws (sample_stress_variation); a third of its recordings are 40-60
  // frames long.
  bool stress = false;
};

const std::vector<Preset>& presets();
const Preset& find_preset(const std::string& name);  // throws std::invalid_argument

// The patients of a preset for a seed (count overridable).
std::vector<PatientSpec> preset_patients(const Preset& preset, std::uint64_t seed,
                                         std::optional<int> patients = std::nullopt);

struct PatientSummary {
  std::string id;
  int depth_frames = 0;
  int color_frames = 0;
  int dropped = 0;
  int repeated = 0;
  double seconds = 0.0;         // all of it
  double frames_seconds = 0.0;  // depth, label and color frames
  double setup_seconds = 0.0;   // phantom and room before the frames
  std::string body;
};

PatientSummary synthesize_patient(const std::filesystem::path& dataset_dir, const PatientSpec& spec,
                                  const SynthOptions& options);

// Writes dataset.yaml and every patient of the preset into `dir`.
std::vector<PatientSummary> synthesize_dataset(const std::filesystem::path& dir,
                                               const Preset& preset, std::uint64_t seed,
                                               std::optional<int> patients,
                                               const SynthOptions& options);

}  // namespace tb::gt
