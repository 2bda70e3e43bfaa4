#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/calibration.hpp"
#include "pipeline/io/dataset.hpp"
#include "pipeline/io/errors.hpp"

namespace tb::io {

struct StreamSummary {
  std::size_t frames = 0;
  std::int64_t first_timestamp_ms = 0;
  std::int64_t last_timestamp_ms = 0;
  double span_s() const {
    return static_cast<double>(last_timestamp_ms - first_timestamp_ms) / 1000.0;
  }
  // Frames per second over the span; 0 when there are fewer than two frames.
  double mean_rate_hz() const;
};

struct PatientInspection {
  std::string id;
  std::optional<PatientInfo> info;
  std::optional<Calibration> calibration;
  StreamSummary depth;
  StreamSummary color;
  bool has_poses = false;
  bool has_manual_picks = false;
  std::vector<std::string> masks;  // the manual masks present
  bool has_reference = false;
  std::size_t reference_points = 0;
  std::size_t reference_triangles = 0;
  bool has_T_frontal_reference = false;
  bool has_frames_csv = false;
  std::size_t label_images = 0;
  std::vector<Problem> problems;
};

struct DatasetInspection {
  std::optional<DatasetInfo> info;
  std::vector<Problem> problems;  // dataset-level
  std::vector<PatientInspection> patients;

  std::size_t problem_count() const;
};

struct InspectOptions {
  std::optional<std::string> patient;  // only this one
  bool decode_images = true;           // decode every frame (finds truncated/corrupt images)
};

// Validates a dataset and gathers what is in it, collecting every problem instead of stopping
// at the first. Never throws for bad data.
DatasetInspection inspect_dataset(const std::filesystem::path& dataset_dir,
                                  const InspectOptions& options = {});

PatientInspection inspect_patient(const std::filesystem::path& dataset_dir, const std::string& id,
                                  bool decode_images = true);

}  // namespace tb::io
