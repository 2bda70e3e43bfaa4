#pragma once

// `torsobench annotate`: a starting point for the manual annotations of a recording that has
// none (README, "Bring your own recording"). The three picks — given, or the automatic pose
// selection's — go to annotations/poses.yaml, and the automatic segmentation of those frames to
// annotations/masks/*.png, for a researcher to review and correct in any image editor (8-bit,
// 0/255) before S1 and `segment` use them as the manual truth.

#include <array>
#include <cstdint>
#include <optional>
#include <string>

#include "pipeline/io/patient.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/segmentation_eval.hpp"

namespace tb::model {

struct AnnotateOptions {
  std::optional<std::array<std::int64_t, 3>> picks;  // L, F, R depth frame ids; else automatic
  int interval_half_width = 0;  // poses.yaml's intervals: each pick +- this many frame ids
  bool overwrite = false;       // replace existing annotations (else an error naming the file)
};

struct AnnotateResult {
  std::array<std::int64_t, 3> picks{};
  bool automatic_picks = false;
  SegmentationEvaluation segmentation;  // its `automatic` masks are the ones written
};

// Writes poses.yaml and, when the segmentation of the picks succeeds, the four masks. Throws
// io::DatasetError naming the file when an annotation exists (without overwrite), a pick is not
// a depth frame of the patient, the automatic selection fails, or a frame cannot be read.
AnnotateResult annotate_patient(const io::Patient& patient, const ReconstructOptions& stages,
                                const AnnotateOptions& options);

}  // namespace tb::model
