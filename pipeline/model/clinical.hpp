#pragma once

// The clinical measures of issue #21 on a surface in the reference's frame, against
// ground_truth/breasts.yaml (the phantom's exact values; on real data, the same file made from
// the reference scan by hand). Design: docs/clinical.md.

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "eval/breast_volume.hpp"

namespace tb::model {

struct BreastsTruth {
  Eigen::Vector3d up = Eigen::Vector3d::UnitY();
  Eigen::Vector3d sternal_notch = Eigen::Vector3d::Zero();
  struct Side {
    double volume_mm3 = 0.0;
    Eigen::Vector3d nipple = Eigen::Vector3d::Zero();
    double fold_height_mm = 0.0;
    std::vector<Eigen::Vector3d> base;  // the footprint's edge, in order
    std::string treatment = "none";     // none, lumpectomy or mastectomy (optional key)
  };
  std::array<Side, 2> sides;  // left, right
};

// Throws io::DatasetError naming the file and the key on bad input.
BreastsTruth read_breasts_truth(const std::filesystem::path& file);
// Moves every point (and turns `up`) by a rigid transform.
void transform_breasts(BreastsTruth& truth, const Eigen::Matrix4d& T);

struct ClinicalMeasures {
  std::array<double, 2> volume_mm3{};
  std::array<Eigen::Vector3d, 2> nipple{};  // the areola's bump on each breast
  std::array<Eigen::Vector3d, 2> apex{};    // the point standing out most from the chest wall
  // Horizontal, from the chest's axis out through each base (a surface's only): which way the
  // breast faces, to split a nipple's error into its depth and its place on the body.
  std::array<Eigen::Vector3d, 2> facing{};
  std::array<double, 2> covered_pct{};
  std::array<double, 2> wall_rms_mm{};  // the chest wall's fit to its ring
  double asymmetry_pct = 0.0;           // 100 (V_left - V_right) / mean(V)
  double inter_nipple_mm = 0.0;
  std::array<double, 2> notch_to_nipple_mm{};
  // The folds' height difference, left minus right along `up`: on a surface, of each breast's
  // lowest point standing 3 mm out of its wall; in the truth, of the bases' lowest points.
  double fold_difference_mm = 0.0;
};

// The measures on a surface (vertices in the reference's frame), each breast over the base of
// `truth` (the same base for the reference and every model, so that a difference is the
// surface's). Throws std::invalid_argument when a breast cannot be measured (no chest wall).
// `peak_points` (optional): the denser points the nipples are sought among (a model's cloud).
ClinicalMeasures measure_breasts(const std::vector<Eigen::Vector3f>& vertices,
                                 const std::vector<Eigen::Vector3i>& faces,
                                 const BreastsTruth& truth,
                                 const std::vector<Eigen::Vector3f>* peak_points = nullptr);

// The truth's own measures (its volumes and nipples).
ClinicalMeasures truth_measures(const BreastsTruth& truth);

}  // namespace tb::model
