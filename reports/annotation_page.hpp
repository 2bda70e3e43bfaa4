#pragma once

// `torsobench annotate --html`: a self-contained page (one HTML file, opened from disk, no
// server) to review and edit a patient's manual annotations. It shows the sequence's frames with
// the pose selection's curve, lets the annotator pick the left, frontal and right frames and
// paint or erase the four masks over the depth map of their frame, and saves poses.yaml and the
// masks as the dataset format wants them (8-bit grey PNG, 0/255) as downloads. Design and the
// page's test: docs/annotation_page.md.

#include <array>
#include <cstdint>
#include <filesystem>
#include <opencv2/core.hpp>
#include <string>

#include "pipeline/io/annotations.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/pose/patient_poses.hpp"

namespace tb::reports {

struct AnnotationPageState {
  std::array<std::int64_t, 3> picks{};  // L, F, R depth frame ids
  std::array<io::FrameInterval, 3> intervals{};
  int interval_half_width = 0;   // the page's default when a pick moves
  std::array<cv::Mat, 4> masks;  // model::kEvaluatedSegments order; empty: none yet
  std::string picks_from;        // what the picks are, for the page's header
};

// Writes the page. Every paired frame is embedded (a colour thumbnail and the shaded depth map,
// at full resolution near the picks and at half elsewhere), so the file grows with the
// recording. Throws io::DatasetError naming the
// patient's files when a pick is not a paired depth frame, and std::runtime_error naming `file`
// when it cannot be written. Returns the file's size in bytes.
std::uintmax_t write_annotation_page(const std::filesystem::path& file, const io::Patient& patient,
                                     const pose::PatientPoses& poses,
                                     const AnnotationPageState& state);

}  // namespace tb::reports
