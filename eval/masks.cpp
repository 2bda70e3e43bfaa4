#include "eval/masks.hpp"

#include <stdexcept>

namespace tb::eval {

MaskScores compare_masks(const cv::Mat& manual, const cv::Mat& automatic) {
  if (manual.type() != CV_8UC1 || automatic.type() != CV_8UC1 ||
      manual.size() != automatic.size()) {
    throw std::invalid_argument(
        "compare_masks needs two 8-bit single-channel masks of the same size");
  }
  MaskScores s;
  for (int y = 0; y < manual.rows; ++y) {
    const auto* a = manual.ptr<std::uint8_t>(y);
    const auto* b = automatic.ptr<std::uint8_t>(y);
    for (int x = 0; x < manual.cols; ++x) {
      const bool in_a = a[x] != 0, in_b = b[x] != 0;
      s.manual_px += in_a;
      s.automatic_px += in_b;
      s.intersection_px += in_a && in_b;
    }
  }
  const long uni = s.manual_px + s.automatic_px - s.intersection_px;
  if (uni == 0) {
    s.jaccard = s.dice = 1.0;
    return s;
  }
  s.jaccard = static_cast<double>(s.intersection_px) / static_cast<double>(uni);
  s.dice = 2.0 * static_cast<double>(s.intersection_px) /
           static_cast<double>(s.manual_px + s.automatic_px);
  s.missing_pct =
      s.manual_px > 0
          ? (1.0 - static_cast<double>(s.intersection_px) / static_cast<double>(s.manual_px)) *
                100.0
          : 0.0;
  return s;
}

}  // namespace tb::eval
