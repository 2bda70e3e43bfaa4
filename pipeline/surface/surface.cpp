#include "pipeline/surface/surface.hpp"

#include <CGAL/Advancing_front_surface_reconstruction.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/jet_smooth_point_set.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>
#include <stdexcept>
#include <string>
#include <unordered_map>

namespace tb::surface {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

void SurfaceOptions::validate() const {
  const auto positive = [](double v, const char* name) {
    if (!(v > 0.0) || !std::isfinite(v))
      throw std::invalid_argument(std::string("surface: ") + name + " must be positive");
  };
  positive(voxel_mm, "voxel_mm");
  positive(max_perimeter_mm, "max_perimeter_mm");
  positive(radius_ratio_bound, "radius_ratio_bound");
  if (smooth_neighbors < 0) throw std::invalid_argument("surface: smooth_neighbors must be >= 0");
  if (!(beta > 0.0 && beta < M_PI / 2))
    throw std::invalid_argument("surface: beta must lie in (0, pi/2) radians");
}

namespace {

// The centroid of each occupied voxel, in the voxels' order (deterministic).
std::vector<Point> thin(const std::vector<Eigen::Vector3f>& points, double voxel) {
  struct Sum {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    int n = 0;
  };
  std::map<std::array<long, 3>, Sum> cells;
  for (const auto& p : points) {
    if (!p.allFinite()) continue;
    const std::array<long, 3> key = {static_cast<long>(std::floor(p.x() / voxel)),
                                     static_cast<long>(std::floor(p.y() / voxel)),
                                     static_cast<long>(std::floor(p.z() / voxel))};
    Sum& s = cells[key];
    s.p += p.cast<double>();
    ++s.n;
  }
  std::vector<Point> out;
  out.reserve(cells.size());
  for (const auto& [key, s] : cells) {
    const Eigen::Vector3d c = s.p / s.n;
    out.emplace_back(c.x(), c.y(), c.z());
  }
  return out;
}

// CGAL's priority for the advancing front with a bound on a candidate facet's perimeter (its
// default is the radius of the smallest empty sphere through the facet's corners).
struct PerimeterBound {
  double bound;
  template <typename AdvancingFront, typename CellHandle>
  double operator()(const AdvancingFront& adv, CellHandle& c, const int& index) const {
    double perimeter = 0.0;
    for (int k = 1; k <= 3; ++k) {
      const int a = (index + k) % 4, b = (index + (k % 3) + 1) % 4;
      perimeter += std::sqrt(CGAL::squared_distance(c->vertex(a)->point(), c->vertex(b)->point()));
      if (perimeter > bound) return adv.infinity();
    }
    return adv.smallest_radius_delaunay_sphere(c, index);
  }
};

Eigen::Vector3d corner(const io::Mesh& m, int v) { return m.vertices[v].cast<double>(); }

Eigen::Vector3d face_normal_area2(const io::Mesh& m, const Eigen::Vector3i& f) {
  return (corner(m, f[1]) - corner(m, f[0])).cross(corner(m, f[2]) - corner(m, f[0]));
}

std::uint64_t edge_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

// Makes every edge shared by two triangles run opposite ways in them (a breadth-first walk per
// connected part), then turns each part to face the camera at the origin by its area-weighted
// vote. Returns the part of each triangle.
std::vector<int> orient(io::Mesh& m) {
  const std::size_t n = m.faces.size();
  std::unordered_map<std::uint64_t, std::vector<int>> by_edge;  // undirected (min, max)
  for (std::size_t f = 0; f < n; ++f) {
    for (int k = 0; k < 3; ++k) {
      const int a = m.faces[f][k], b = m.faces[f][(k + 1) % 3];
      by_edge[edge_key(std::min(a, b), std::max(a, b))].push_back(static_cast<int>(f));
    }
  }
  const auto has_directed = [&](const Eigen::Vector3i& f, int a, int b) {
    for (int k = 0; k < 3; ++k)
      if (f[k] == a && f[(k + 1) % 3] == b) return true;
    return false;
  };
  std::vector<int> part(n, -1);
  int parts = 0;
  std::vector<int> queue;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (part[seed] >= 0) continue;
    part[seed] = parts;
    queue.assign(1, static_cast<int>(seed));
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const Eigen::Vector3i f = m.faces[queue[q]];
      for (int k = 0; k < 3; ++k) {
        const int a = f[k], b = f[(k + 1) % 3];
        const auto& list = by_edge[edge_key(std::min(a, b), std::max(a, b))];
        if (list.size() != 2) continue;  // a boundary or a non-manifold edge: no neighbour
        const int g = list[0] == queue[q] ? list[1] : list[0];
        if (part[g] >= 0) continue;
        // Consistent: the neighbour runs the shared edge b -> a.
        if (has_directed(m.faces[g], a, b)) std::swap(m.faces[g][1], m.faces[g][2]);
        part[g] = parts;
        queue.push_back(g);
      }
    }
    ++parts;
  }
  std::vector<double> vote(parts, 0.0);
  for (std::size_t f = 0; f < n; ++f) {
    const Eigen::Vector3d c =
        (corner(m, m.faces[f][0]) + corner(m, m.faces[f][1]) + corner(m, m.faces[f][2])) / 3.0;
    vote[part[f]] += face_normal_area2(m, m.faces[f]).dot(-c.normalized());
  }
  for (std::size_t f = 0; f < n; ++f)
    if (vote[part[f]] < 0.0) std::swap(m.faces[f][1], m.faces[f][2]);
  return part;
}

}  // namespace

io::Mesh reconstruct_surface(const std::vector<Eigen::Vector3f>& points, const SurfaceOptions& o,
                             SurfaceStats* stats) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  std::vector<Point> thinned = thin(points, o.voxel_mm);
  if (thinned.size() < 4)
    throw std::invalid_argument("surface: fewer than 4 points (after thinning) to mesh");
  if (o.smooth_neighbors > 0 && thinned.size() > static_cast<std::size_t>(o.smooth_neighbors))
    CGAL::jet_smooth_point_set<CGAL::Sequential_tag>(thinned, o.smooth_neighbors);
  std::vector<std::array<std::size_t, 3>> facets;
  CGAL::advancing_front_surface_reconstruction(
      thinned.begin(), thinned.end(), std::back_inserter(facets),
      PerimeterBound{o.max_perimeter_mm}, o.radius_ratio_bound, o.beta);
  io::Mesh mesh;
  mesh.vertices.reserve(thinned.size());
  for (const Point& p : thinned)
    mesh.vertices.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z()));
  for (const auto& f : facets)
    mesh.faces.emplace_back(static_cast<int>(f[0]), static_cast<int>(f[1]), static_cast<int>(f[2]));
  orient(mesh);
  // Vertex normals: the area-weighted mean of the faces around.
  std::vector<Eigen::Vector3d> normals(mesh.vertices.size(), Eigen::Vector3d::Zero());
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d n = face_normal_area2(mesh, f);
    for (int k = 0; k < 3; ++k) normals[f[k]] += n;
  }
  mesh.normals.reserve(normals.size());
  for (const auto& n : normals)
    mesh.normals.push_back(n.norm() > 0.0 ? n.normalized().cast<float>()
                                          : Eigen::Vector3f(0.0f, 0.0f, -1.0f));
  if (stats) {
    stats->input_points = points.size();
    stats->thinned_points = thinned.size();
    stats->triangles = mesh.faces.size();
    measure_boundary(mesh, *stats);
    stats->time_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  }
  return mesh;
}

void measure_boundary(const io::Mesh& m, SurfaceStats& s) {
  s.area_mm2 = 0.0;
  std::unordered_map<std::uint64_t, int> undirected;
  for (const auto& f : m.faces) {
    s.area_mm2 += 0.5 * face_normal_area2(m, f).norm();
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      ++undirected[edge_key(std::min(a, b), std::max(a, b))];
    }
  }
  // Boundary edges, each in its triangle's direction; the loops follow them head to tail.
  std::unordered_multimap<int, int> next;
  for (const auto& f : m.faces) {
    for (int k = 0; k < 3; ++k) {
      const int a = f[k], b = f[(k + 1) % 3];
      if (undirected[edge_key(std::min(a, b), std::max(a, b))] == 1) next.emplace(a, b);
    }
  }
  // The connected part of each vertex (through the triangles), to find each part's outer loop.
  std::vector<int> root(m.vertices.size());
  for (std::size_t i = 0; i < root.size(); ++i) root[i] = static_cast<int>(i);
  const auto find = [&](int v) {
    while (root[v] != v) v = root[v] = root[root[v]];
    return v;
  };
  for (const auto& f : m.faces) {
    for (int k = 1; k < 3; ++k) {
      const int a = find(f[0]), b = find(f[k]);
      if (a != b) root[b] = a;
    }
  }
  struct Loop {
    int part;
    double length;
    double area;
  };
  std::vector<Loop> loops;
  while (!next.empty()) {
    auto it = next.begin();
    const int start = it->first;
    std::vector<int> loop = {start};
    int at = it->second;
    next.erase(it);
    while (at != start) {
      loop.push_back(at);
      const auto step = next.find(at);
      if (step == next.end()) break;  // an open chain at a non-manifold vertex: ends here
      at = step->second;
      next.erase(step);
    }
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (const int v : loop) c += corner(m, v);
    c /= static_cast<double>(loop.size());
    double length = 0.0;
    double area = 0.0;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector3d a = corner(m, loop[i]), b = corner(m, loop[(i + 1) % loop.size()]);
      length += (b - a).norm();
      area += 0.5 * (a - c).cross(b - c).norm();
    }
    loops.push_back({find(start), length, area});
  }
  std::map<int, std::size_t> outer;  // per part, its longest loop
  for (std::size_t i = 0; i < loops.size(); ++i) {
    auto [it, fresh] = outer.emplace(loops[i].part, i);
    if (!fresh && loops[i].length > loops[it->second].length) it->second = i;
  }
  s.holes = 0;
  s.hole_area_mm2 = 0.0;
  s.outer_boundary_mm = 0.0;
  for (std::size_t i = 0; i < loops.size(); ++i) {
    if (outer[loops[i].part] == i) {
      s.outer_boundary_mm += loops[i].length;
      continue;
    }
    ++s.holes;
    s.hole_area_mm2 += loops[i].area;
  }
}

std::vector<Eigen::Vector3f> sample_surface(const io::Mesh& m, double spacing) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& f : m.faces) {
    const Eigen::Vector3d a = corner(m, f[0]), b = corner(m, f[1]), c = corner(m, f[2]);
    const double area = 0.5 * (b - a).cross(c - a).norm();
    const int n = std::max(1, static_cast<int>(std::lround(std::sqrt(area) / spacing)));
    // The centroids of the n² sub-triangles of an n-fold subdivision: each stands for area / n².
    for (int i = 0; i < n; ++i) {
      for (int j = 0; i + j < n; ++j) {
        const double u = (i + 1.0 / 3.0) / n, v = (j + 1.0 / 3.0) / n;
        out.push_back((a + u * (b - a) + v * (c - a)).cast<float>());
        if (i + j < n - 1) {
          const double u2 = (i + 2.0 / 3.0) / n, v2 = (j + 2.0 / 3.0) / n;
          out.push_back((a + u2 * (b - a) + v2 * (c - a)).cast<float>());
        }
      }
    }
  }
  return out;
}

}  // namespace tb::surface
