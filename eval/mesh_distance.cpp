#include "eval/mesh_distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "eval/nearest.hpp"

namespace tb::eval {

struct MeshDistance::Impl {
  using K = CGAL::Simple_cartesian<double>;
  using Triangles = std::vector<K::Triangle_3>;
  using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
  using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

  Triangles triangles;
  Tree tree;
  std::vector<Eigen::Vector3f> used_vertices;  // vertices of kept triangles: distance hints
  std::unique_ptr<NearestNeighbors> hints;
};

MeshDistance::MeshDistance(const std::vector<Eigen::Vector3f>& vertices,
                           const std::vector<Eigen::Vector3i>& faces)
    : impl_(std::make_unique<Impl>()) {
  using P = Impl::K::Point_3;
  impl_->triangles.reserve(faces.size());
  std::vector<char> used(vertices.size(), 0);
  const auto n = static_cast<int>(vertices.size());
  for (const auto& f : faces) {
    if (f.minCoeff() < 0 || f.maxCoeff() >= n)
      throw std::invalid_argument("face index out of range");
    const Eigen::Vector3d a = vertices[static_cast<std::size_t>(f[0])].cast<double>();
    const Eigen::Vector3d b = vertices[static_cast<std::size_t>(f[1])].cast<double>();
    const Eigen::Vector3d c = vertices[static_cast<std::size_t>(f[2])].cast<double>();
    if ((b - a).cross(c - a).norm() <= 1e-12) continue;  // degenerate
    impl_->triangles.emplace_back(P(a.x(), a.y(), a.z()), P(b.x(), b.y(), b.z()),
                                  P(c.x(), c.y(), c.z()));
    used[static_cast<std::size_t>(f[0])] = used[static_cast<std::size_t>(f[1])] =
        used[static_cast<std::size_t>(f[2])] = 1;
  }
  if (impl_->triangles.empty()) throw std::invalid_argument("mesh has no non-degenerate triangle");
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  // Each query starts from a hint: the nearest surface vertex, found in a k-d tree of our own
  // (cheaper to build than CGAL's internal one). The hint only bounds the search: results are
  // exact.
  impl_->tree.do_not_accelerate_distance_queries();
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    if (used[i]) impl_->used_vertices.push_back(vertices[i]);
  }
  impl_->hints = std::make_unique<NearestNeighbors>(impl_->used_vertices);
}

MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;
MeshDistance& MeshDistance::operator=(MeshDistance&&) noexcept = default;

namespace {
template <class Impl>
typename Impl::K::Point_3 hint_for(const Impl& impl, const Eigen::Vector3d& q) {
  float sq = 0.0f;
  const Eigen::Vector3f& h = impl.used_vertices[impl.hints->nearest(q.cast<float>(), sq)];
  return {h.x(), h.y(), h.z()};
}
}  // namespace

double MeshDistance::distance(const Eigen::Vector3d& q) const {
  const Impl::K::Point_3 query(q.x(), q.y(), q.z());
  return std::sqrt(impl_->tree.squared_distance(query, hint_for(*impl_, q)));
}

Eigen::Vector3d MeshDistance::closest_point(const Eigen::Vector3d& q) const {
  const Impl::K::Point_3 query(q.x(), q.y(), q.z());
  const auto p = impl_->tree.closest_point(query, hint_for(*impl_, q));
  return {p.x(), p.y(), p.z()};
}

std::size_t MeshDistance::triangles() const { return impl_->triangles.size(); }

}  // namespace tb::eval
