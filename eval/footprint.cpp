#include "eval/footprint.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "eval/nearest.hpp"

namespace tb::eval {

MeshFootprint::MeshFootprint(const std::vector<Eigen::Vector3f>& vertices,
                             const std::vector<Eigen::Vector3i>& faces, double margin_mm,
                             double spacing_mm)
    : margin_(margin_mm) {
  if (!(margin_mm > 0.0) || !(spacing_mm > 0.0)) {
    throw std::invalid_argument("footprint: margin and spacing must be > 0");
  }
  // An edge is a boundary edge when one triangle uses it (a degenerate triangle counts too: it
  // has no area, but it is rare and the margin is small).
  std::map<std::pair<int, int>, int> uses;
  for (const auto& f : faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      ++uses[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::vector<Eigen::Vector3f> samples;
  for (const auto& [edge, n] : uses) {
    if (n != 1) continue;
    ++edges_;
    const Eigen::Vector3f& p = vertices.at(static_cast<std::size_t>(edge.first));
    const Eigen::Vector3f& q = vertices.at(static_cast<std::size_t>(edge.second));
    const int steps = std::max(1, static_cast<int>(std::ceil((q - p).norm() / spacing_mm)));
    for (int s = 0; s <= steps; ++s)
      samples.push_back(p + (q - p) * (static_cast<float>(s) / steps));
  }
  if (!samples.empty()) samples_ = std::make_unique<NearestNeighbors>(samples);
}

MeshFootprint::~MeshFootprint() = default;
MeshFootprint::MeshFootprint(MeshFootprint&&) noexcept = default;
MeshFootprint& MeshFootprint::operator=(MeshFootprint&&) noexcept = default;

bool MeshFootprint::on_boundary(const Eigen::Vector3d& surface_point) const {
  if (!samples_) return false;
  // Whether any sample lies within the margin: a search bounded by it prunes at once where none
  // does (most of the surface), where an unbounded nearest-sample query would not. The bound is
  // the largest float not above margin^2, one ulp up because the search keeps only nearer points:
  // the same test as `nearest sample's float squared distance <= margin^2`.
  float limit = static_cast<float>(margin_ * margin_);
  if (static_cast<double>(limit) > margin_ * margin_) limit = std::nextafter(limit, 0.0f);
  float sq = 0.0f;
  return samples_->nearest_within(surface_point.cast<float>(), std::nextafter(limit, INFINITY),
                                  sq) != NearestNeighbors::npos;
}

}  // namespace tb::eval
