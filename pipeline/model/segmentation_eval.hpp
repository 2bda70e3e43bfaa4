#pragma once

// The segmentation evaluation of thesis §5.2 for one patient: the automatic segmentation run on
// the manually picked frames and scored against the manual masks. Shared by `torsobench segment`
// and the sweep runner, which puts the scores in every row of the patient.

#include <array>
#include <optional>
#include <string>

#include "eval/masks.hpp"
#include "pipeline/io/patient.hpp"
#include "pipeline/segmentation/segmentation.hpp"

namespace tb::model {

// The four evaluated segments, in the column order of thesis tables B.3-B.5.
inline constexpr std::array<const char*, 4> kEvaluatedSegments = {"wPC_F", "rPC_F", "rPC_R",
                                                                  "rPC_L"};

struct SegmentationEvaluation {
  std::string status = "ok";  // ok | failed (a stage could not go on; message says which)
  std::string message;
  std::array<cv::Mat, 3> depth;  // the manual frames, io::kViews order (L, F, R)
  seg::FrontalSegmentation frontal;
  std::array<seg::LateralSegmentation, 2> lateral;        // R, L (the order of the segments)
  std::array<cv::Mat, 4> automatic;                       // kEvaluatedSegments order
  std::array<std::optional<eval::MaskScores>, 4> scores;  // empty: no mask or no segment
};

// Throws io::DatasetError / std::runtime_error naming the file when the patient has no manual
// picks or a picked frame cannot be read.
SegmentationEvaluation evaluate_segmentation(const io::Patient& patient,
                                             const seg::SegmentationParams& params);

}  // namespace tb::model
