#include "eval/mesh_distance.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace tb::eval {

namespace {
using K = CGAL::Simple_cartesian<double>;
using Triangles = std::vector<K::Triangle_3>;
using Primitive = CGAL::AABB_triangle_primitive<K, Triangles::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;
using Node = CGAL::AABB_node<Tree::AABB_traits>;
}  // namespace

struct MeshDistance::Impl {
  Triangles triangles;
  Tree tree;
};

MeshDistance::MeshDistance(const std::vector<Eigen::Vector3f>& vertices,
                           const std::vector<Eigen::Vector3i>& faces)
    : impl_(std::make_unique<Impl>()) {
  using P = K::Point_3;
  impl_->triangles.reserve(faces.size());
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
  }
  if (impl_->triangles.empty()) throw std::invalid_argument("mesh has no non-degenerate triangle");
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  // The queries traverse it nearest box first (ClosestTraits) and need no starting hint: CGAL's
  // own hint structure, a k-d tree of the primitives, is not built.
  impl_->tree.do_not_accelerate_distance_queries();
}

MeshDistance::~MeshDistance() = default;
MeshDistance::MeshDistance(MeshDistance&&) noexcept = default;
MeshDistance& MeshDistance::operator=(MeshDistance&&) noexcept = default;

namespace {

// The closest point of triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5): which
// Voronoi region of the triangle p lies in, from six dot products, then the projection onto that
// vertex, edge or face. The same point CGAL's generic projection finds, in a few dozen flops.
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

Eigen::Vector3d to_eigen(const K::Point_3& p) { return {p.x(), p.y(), p.z()}; }

// A traversal of CGAL's tree for the closest point, nearer box first (traversal_with_priority):
// the first leaves reached hold a near triangle, so the search radius shrinks at once and most
// boxes are pruned; no starting hint is needed. A box is entered when its squared distance is
// below the best so far, so the result is the exact closest point, as with CGAL's own search.
class ClosestTraits {
 public:
  using Priority = double;
  explicit ClosestTraits(const Eigen::Vector3d& query) : q_(query) {}

  bool go_further() const { return true; }
  void intersection(const K::Point_3&, const Primitive& primitive) {
    const K::Triangle_3& t = primitive.datum();
    const Eigen::Vector3d c = closest_on_triangle(q_, to_eigen(t.vertex(0)), to_eigen(t.vertex(1)),
                                                  to_eigen(t.vertex(2)));
    const double d2 = (c - q_).squaredNorm();
    if (d2 < best_d2_) {
      best_d2_ = d2;
      best_ = c;
    }
  }
  bool do_intersect(const K::Point_3&, const Node& node) const { return box_d2(node) < best_d2_; }
  std::pair<bool, Priority> do_intersect_with_priority(const K::Point_3&, const Node& node) const {
    const double d2 = box_d2(node);
    return {d2 < best_d2_, -d2};  // the higher priority (the nearer box) is visited first
  }
  const Eigen::Vector3d& closest() const { return best_; }
  double squared_distance() const { return best_d2_; }

 private:
  double box_d2(const Node& node) const {
    const CGAL::Bbox_3& b = node.bbox();
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double v = q_[i];
      const double lo = b.min(i), hi = b.max(i);
      const double e = v < lo ? lo - v : (v > hi ? v - hi : 0.0);
      d2 += e * e;
    }
    return d2;
  }

  Eigen::Vector3d q_;
  Eigen::Vector3d best_ = Eigen::Vector3d::Zero();
  double best_d2_ = std::numeric_limits<double>::infinity();
};

ClosestTraits closest(const Tree& tree, const Eigen::Vector3d& q) {
  ClosestTraits traits(q);
  tree.traversal_with_priority(K::Point_3(q.x(), q.y(), q.z()), traits);
  return traits;
}

}  // namespace

double MeshDistance::distance(const Eigen::Vector3d& q) const {
  return std::sqrt(closest(impl_->tree, q).squared_distance());
}

Eigen::Vector3d MeshDistance::closest_point(const Eigen::Vector3d& q) const {
  return closest(impl_->tree, q).closest();
}

std::size_t MeshDistance::triangles() const { return impl_->triangles.size(); }

}  // namespace tb::eval
