#pragma once

// Distances between a model and a reference surface, as CloudCompare's C2C / C2M report them,
// plus the statistics the thesis's tables (B.13–B.24) and reviewers need. Millimetres.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "eval/summary.hpp"

namespace tb::eval {

// A surface to measure against: points, and triangles when it is a mesh.
struct Surface {
  const std::vector<Eigen::Vector3f>& vertices;
  const std::vector<Eigen::Vector3i>& faces;  // may be empty: a cloud
};

enum class TargetKind {
  Auto,   // closest point on the triangles when the target has faces, else nearest vertex
  Cloud,  // nearest vertex (CloudCompare C2C)
  Mesh,   // closest point on the triangles (CloudCompare C2M); requires faces
};

// What to do with distances above max_mm.
enum class LimitMode { None, Clamp, Crop };

struct DistanceOptions {
  TargetKind target = TargetKind::Auto;
  LimitMode limit = LimitMode::None;
  double max_mm = 0.0;  // with Clamp or Crop: values above are clamped to it, or left out
};

struct OneSided {
  std::string direction;          // e.g. "model_to_reference"
  bool to_mesh = false;           // distances to triangles (true) or to the nearest vertex
  std::vector<double> distances;  // per source point (NaN for cropped points)
  std::size_t cropped = 0;        // points left out by Crop
  std::size_t clamped = 0;        // values clamped by Clamp
  Summary stats;                  // over the kept values; max is the one-sided Hausdorff distance
};

// Distances from every point of `source` to `target`, with OpenMP.
OneSided one_sided_distances(const std::vector<Eigen::Vector3f>& source, const Surface& target,
                             const DistanceOptions& options, const std::string& direction);

// A OneSided from distances measured elsewhere (e.g. assembled from parts): the limit applied and
// the statistics taken as one_sided_distances does.
OneSided one_sided_from(std::vector<double> distances, bool to_mesh, const DistanceOptions& options,
                        const std::string& direction);

class MeshDistance;

// The same against a mesh prepared once (MeshDistance) and queried for many sources: the sweep
// measures every model of a patient against one reference scan.
OneSided one_sided_distances_to_mesh(const std::vector<Eigen::Vector3f>& source,
                                     const MeshDistance& target, const DistanceOptions& options,
                                     const std::string& direction);

class MeshFootprint;

// The same, and per source point whether its closest point on the mesh lies inside the mesh's
// footprint (not on its boundary: eval/footprint.hpp); `inside` gets one flag per source point.
OneSided one_sided_distances_to_mesh(const std::vector<Eigen::Vector3f>& source,
                                     const MeshDistance& target, const MeshFootprint& footprint,
                                     std::vector<char>& inside, const DistanceOptions& options,
                                     const std::string& direction);

// Summary of the finite values whose flag is set (one flag per value).
Summary summarize_where(const std::vector<double>& values, const std::vector<char>& keep);

// The scores of Tanks and Temples (Knapitsch et al. 2017) at a threshold, in percent:
// precision, the share of model points within tau of the reference; recall, the share of
// reference points within tau of the model (the reference's coverage); F, their harmonic mean.
struct ThresholdScore {
  double tau_mm = 0.0;
  double precision_pct = 0.0, recall_pct = 0.0, fscore_pct = 0.0;
};
ThresholdScore threshold_score(const OneSided& model_to_reference,
                               const OneSided& reference_to_model, double tau_mm);

struct Comparison {
  OneSided reference_to_model;
  OneSided model_to_reference;
  double hausdorff_mm = 0.0;  // symmetric: max of both one-sided maxima
  double chamfer_mm = 0.0;    // sum of the two one-sided means (not squared)
  // Model->reference over the model points inside the reference's footprint, and their share;
  // known when the reference is a mesh with a footprint.
  std::optional<Summary> model_to_reference_inside;
  std::optional<double> inside_share_pct;
  std::vector<ThresholdScore> scores;  // at kScoreThresholdsMm, when computed
};

// The thresholds the sweep scores at (mm).
inline constexpr double kScoreThresholdsMm[] = {2.0, 5.0, 10.0};

Comparison compare_surfaces(const Surface& reference, const Surface& model,
                            const DistanceOptions& options);

}  // namespace tb::eval
