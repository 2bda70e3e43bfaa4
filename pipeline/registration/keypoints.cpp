#include "pipeline/registration/keypoints.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>

#include <algorithm>

namespace tb::reg {

std::vector<std::size_t> delaunay_boundary_keypoints(const std::vector<Eigen::Vector3f>& points) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_3<std::size_t, K>;
  using Tds = CGAL::Triangulation_data_structure_3<Vb>;
  using Delaunay = CGAL::Delaunay_triangulation_3<K, Tds>;
  std::vector<std::size_t> all(points.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  if (points.size() < 4) return all;
  std::vector<std::pair<K::Point_3, std::size_t>> input;
  input.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    input.emplace_back(K::Point_3(points[i].x(), points[i].y(), points[i].z()), i);
  const Delaunay dt(input.begin(), input.end());
  if (dt.dimension() < 3) return all;
  std::vector<Delaunay::Vertex_handle> hull;
  dt.adjacent_vertices(dt.infinite_vertex(), std::back_inserter(hull));
  std::vector<std::size_t> out;
  out.reserve(hull.size());
  for (const auto& v : hull) out.push_back(v->info());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace tb::reg
