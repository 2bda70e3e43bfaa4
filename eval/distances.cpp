#include "eval/distances.hpp"

#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "eval/footprint.hpp"
#include "eval/mesh_distance.hpp"
#include "eval/nearest.hpp"

namespace tb::eval {

namespace {

// A built target surface: nearest vertex (cloud) or closest point on the triangles (mesh).
class Target {
 public:
  Target(const Surface& target, const DistanceOptions& options, const std::string& direction) {
    if (target.vertices.empty())
      throw std::invalid_argument(direction + ": the target surface is empty");
    to_mesh_ = options.target == TargetKind::Mesh ||
               (options.target == TargetKind::Auto && !target.faces.empty());
    if (to_mesh_ && target.faces.empty()) {
      throw std::invalid_argument(direction + ": mesh distances need a target with triangles");
    }
    if (options.limit != LimitMode::None && !(options.max_mm > 0.0)) {
      throw std::invalid_argument("a distance limit needs max_mm > 0");
    }
    if (to_mesh_) {
      mesh_.emplace(target.vertices, target.faces);
    } else {
      vertices_ = &target.vertices;
      nn_.emplace(target.vertices);
    }
  }

  bool to_mesh() const { return to_mesh_; }

  double distance(const Eigen::Vector3f& q) const {
    if (to_mesh_) return mesh_->distance(q.cast<double>());
    float sq = 0.0f;
    const std::size_t j = nn_->nearest(q, sq);
    // Recompute in double: the tree works in float.
    return (q.cast<double>() - (*vertices_)[j].cast<double>()).norm();
  }

 private:
  bool to_mesh_ = false;
  std::optional<MeshDistance> mesh_;
  std::optional<NearestNeighbors> nn_;
  const std::vector<Eigen::Vector3f>* vertices_ = nullptr;
};

template <typename DistanceTo>
OneSided measure_with(const std::vector<Eigen::Vector3f>& source, bool to_mesh,
                      const DistanceTo& distance, const DistanceOptions& options,
                      const std::string& direction) {
  if (options.limit != LimitMode::None && !(options.max_mm > 0.0)) {
    throw std::invalid_argument("a distance limit needs max_mm > 0");
  }
  std::vector<double> distances(source.size());
  const auto n = static_cast<long>(source.size());
#pragma omp parallel for schedule(static, 256)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    distances[k] = distance(k, source[k]);
  }
  return one_sided_from(std::move(distances), to_mesh, options, direction);
}

}  // namespace

OneSided one_sided_from(std::vector<double> distances, bool to_mesh, const DistanceOptions& options,
                        const std::string& direction) {
  if (options.limit != LimitMode::None && !(options.max_mm > 0.0)) {
    throw std::invalid_argument("a distance limit needs max_mm > 0");
  }
  OneSided out;
  out.direction = direction;
  out.to_mesh = to_mesh;
  out.distances = std::move(distances);
  std::vector<double> kept;
  kept.reserve(out.distances.size());
  for (double& d : out.distances) {
    if (options.limit == LimitMode::Clamp && d > options.max_mm) {
      d = options.max_mm;
      ++out.clamped;
    } else if (options.limit == LimitMode::Crop && d > options.max_mm) {
      d = std::numeric_limits<double>::quiet_NaN();
      ++out.cropped;
      continue;
    }
    kept.push_back(d);
  }
  out.stats = summarize(std::move(kept));
  return out;
}

namespace {

OneSided measure(const std::vector<Eigen::Vector3f>& source, const Target& target,
                 const DistanceOptions& options, const std::string& direction) {
  return measure_with(
      source, target.to_mesh(),
      [&](std::size_t, const Eigen::Vector3f& q) { return target.distance(q); }, options,
      direction);
}

}  // namespace

OneSided one_sided_distances_to_mesh(const std::vector<Eigen::Vector3f>& source,
                                     const MeshDistance& target, const DistanceOptions& options,
                                     const std::string& direction) {
  return measure_with(
      source, true,
      [&](std::size_t, const Eigen::Vector3f& q) { return target.distance(q.cast<double>()); },
      options, direction);
}

OneSided one_sided_distances_to_mesh(const std::vector<Eigen::Vector3f>& source,
                                     const MeshDistance& target, const MeshFootprint& footprint,
                                     std::vector<char>& inside, const DistanceOptions& options,
                                     const std::string& direction) {
  inside.assign(source.size(), 0);
  return measure_with(
      source, true,
      [&](std::size_t k, const Eigen::Vector3f& q) {
        const Eigen::Vector3d c = target.closest_point(q.cast<double>());
        inside[k] = !footprint.on_boundary(c);
        return (q.cast<double>() - c).norm();
      },
      options, direction);
}

ThresholdScore threshold_score(const OneSided& model_to_reference,
                               const OneSided& reference_to_model, double tau_mm) {
  const auto share = [&](const std::vector<double>& d) {
    if (d.empty()) return 0.0;
    std::size_t n = 0;
    for (const double x : d) n += x < tau_mm;  // NaN (cropped) counts as beyond
    return 100.0 * static_cast<double>(n) / static_cast<double>(d.size());
  };
  ThresholdScore s;
  s.tau_mm = tau_mm;
  s.precision_pct = share(model_to_reference.distances);
  s.recall_pct = share(reference_to_model.distances);
  const double sum = s.precision_pct + s.recall_pct;
  s.fscore_pct = sum > 0.0 ? 2.0 * s.precision_pct * s.recall_pct / sum : 0.0;
  return s;
}

Summary summarize_where(const std::vector<double>& values, const std::vector<char>& keep) {
  if (keep.size() != values.size()) {
    throw std::invalid_argument("summarize_where: one flag per value is needed");
  }
  std::vector<double> kept;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (keep[i] && std::isfinite(values[i])) kept.push_back(values[i]);
  }
  return summarize(std::move(kept));
}

OneSided one_sided_distances(const std::vector<Eigen::Vector3f>& source, const Surface& target,
                             const DistanceOptions& options, const std::string& direction) {
  return measure(source, Target(target, options, direction), options, direction);
}

Comparison compare_surfaces(const Surface& reference, const Surface& model,
                            const DistanceOptions& options) {
  // Both search structures are built at once (an AABB tree build is sequential), then each
  // direction's queries use every core.
  std::optional<Target> to_model, to_reference;
  std::string error;
#pragma omp parallel sections
  {
#pragma omp section
    {
      try {
        to_model.emplace(model, options, "reference_to_model");
      } catch (const std::exception& e) {
#pragma omp critical(tb_eval_error)
        error = e.what();
      }
    }
#pragma omp section
    {
      try {
        to_reference.emplace(reference, options, "model_to_reference");
      } catch (const std::exception& e) {
#pragma omp critical(tb_eval_error)
        error = e.what();
      }
    }
  }
  if (!error.empty()) throw std::invalid_argument(error);
  Comparison c;
  c.reference_to_model = measure(reference.vertices, *to_model, options, "reference_to_model");
  c.model_to_reference = measure(model.vertices, *to_reference, options, "model_to_reference");
  c.hausdorff_mm = std::max(c.reference_to_model.stats.max, c.model_to_reference.stats.max);
  c.chamfer_mm = c.reference_to_model.stats.mean + c.model_to_reference.stats.mean;
  return c;
}

}  // namespace tb::eval
