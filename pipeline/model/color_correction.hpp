#pragma once

// The model's colours against the HD photos (issue #21, docs/color.md): optionally the previous
// framework's closest-point and spherical interpolation of the lateral views' colours from the
// frontal one's, then its colour transfer (thesis eq. 3.1, pipeline/cloud/color_transfer.hpp) per
// view, from the Kinect colours of that view's points to the statistics of its HD photo's body,
// then the points no view coloured (black) take their nearest coloured neighbour's colour; and the
// score, CIEDE2000 against the reference's vertex colours (on the phantom the true albedo).

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "pipeline/io/patient.hpp"
#include "pipeline/model/reconstruct.hpp"
#include "pipeline/model/reference_eval.hpp"

namespace tb::model {

struct ColorCorrection {
  std::size_t filled = 0;        // points no view coloured, given their neighbour's colour
  std::size_t from_frontal = 0;  // lateral points given their closest frontal point's colour
  std::size_t interpolated = 0;  // lateral points given the frontal colour on their sphere
};

// The previous framework's first two steps (thesis chapter 3, docs/color.md), before the
// transfer: (1) each lateral point within `closest_mm` of a frontal point takes that point's
// colour; (2) each lateral point left, within `sphere_mm` of its side's nipple, takes the
// colour of the frontal points on the same sphere about the nipple (radius within
// `shell_mm`), nearest in direction, weighted by the inverse angle.
struct FrontalColoring {
  double closest_mm = 2.0;
  double sphere_mm = 150.0;
  double shell_mm = 1.0;
  std::size_t neighbours = 4;
};

// The nipples the interpolation is centred on, left and right, in the model's frame.
using Nipples = std::array<Eigen::Vector3d, 2>;

// Steps (1) and (2) on r.model's lateral views' points (model order: frontal, left, right; the
// left view's about the left nipple), counted into `out`. Throws std::invalid_argument when the
// model has no colours or an option is not positive.
void color_from_frontal(Reconstruction& r, const Nipples& nipples, const FrontalColoring& options,
                        ColorCorrection& out);

// Corrects r.model.rgb in place: with `nipples`, steps (1) and (2) above first, then the
// transfer of eq. 3.1 per view and the fill. Throws io::DatasetError naming the file when a
// view's HD photo or mask (ground_truth/hd/) is missing or unreadable, or a mask holds no body;
// std::invalid_argument when the model has no colours.
ColorCorrection correct_model_colors(const io::Patient& patient, Reconstruction& r,
                                     const Nipples* nipples = nullptr,
                                     const FrontalColoring& options = {});

struct ColorScore {
  double mean_de00 = 0.0, p95_de00 = 0.0;  // model point vs the nearest reference vertex
  double seam_de00 = 0.0;      // a lateral point vs the nearest frontal one within 3 mm (mean)
  std::size_t points = 0;      // coloured model points within 5 mm of the reference
  double uncolored_pct = 0.0;  // model points without a colour (black)
};

// The score of a model's colours: the model's points placed as compare_with_reference places
// them, each paired once with its nearest reference vertex (within 5 mm) and each lateral point
// with its nearest frontal point (within 3 mm), so that the colours before and after the
// transfer are scored on the same pairs. Throws std::invalid_argument when the reference has no
// vertex colours.
class ColorScorer {
 public:
  ColorScorer(const ReferenceScan& reference, const Reconstruction& r, const FrontalShare* share);
  // Throws std::invalid_argument when `rgb` is not one colour per model point.
  ColorScore score(const std::vector<std::array<std::uint8_t, 3>>& rgb) const;

 private:
  const io::Mesh* reference_;
  std::vector<std::size_t> vertex_;                         // per model point, or npos
  std::vector<std::pair<std::size_t, std::size_t>> seams_;  // (lateral, frontal) points
};

}  // namespace tb::model
