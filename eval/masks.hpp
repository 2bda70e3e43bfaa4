#pragma once

// Segmentation similarity (thesis §5.2): Jaccard (eq. 5.1), Sørensen-Dice (eq. 5.2) and the
// missing area (eq. 5.3), with A the manual (reference) mask and B the automatic one.

#include <opencv2/core.hpp>

namespace tb::eval {

struct MaskScores {
  double jaccard = 0.0;      // |A∩B| / |A∪B|
  double dice = 0.0;         // 2|A∩B| / (|A| + |B|)
  double missing_pct = 0.0;  // (1 - |A∩B| / |A|) * 100
  long manual_px = 0, automatic_px = 0, intersection_px = 0;
};

// Masks: CV_8UC1 of the same size, non-zero = inside. Two empty masks score 1 / 1 / 0; an empty
// manual mask against a non-empty automatic one scores 0 / 0 / 0.
MaskScores compare_masks(const cv::Mat& manual, const cv::Mat& automatic);

}  // namespace tb::eval
