#include "eval/breast_volume.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tb::eval {
namespace {

// The surface counts within this distance of the base plane: a breast stands out less, and the
// back of a closed scan lies farther behind.
constexpr double kSlabMm = 120.0;

bool inside(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
      in = !in;
  }
  return in;
}

double distance_to_boundary(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d d = poly[i] - poly[j];
    const double t = std::clamp((p - poly[j]).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (p - poly[j] - t * d).norm());
  }
  return best;
}

Eigen::Matrix<double, 6, 1> basis(double u, double v) {
  Eigen::Matrix<double, 6, 1> b;
  b << 1.0, u, v, u * u, u * v, v * v;
  return b;
}

}  // namespace

BreastVolume breast_volume(const std::vector<Eigen::Vector3f>& vertices,
                           const std::vector<Eigen::Vector3i>& faces,
                           const std::vector<Eigen::Vector3d>& footprint,
                           const BreastVolumeOptions& o) {
  if (footprint.size() < 3) throw std::invalid_argument("breast_volume: the base needs 3 points");
  if (faces.empty()) throw std::invalid_argument("breast_volume: the surface has no triangles");
  if (!(o.grid_mm > 0.0) || !(o.ring_mm > 0.0))
    throw std::invalid_argument("breast_volume: grid_mm and ring_mm must be positive");
  // The base plane and its frame.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : footprint) c += p;
  c /= static_cast<double>(footprint.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : footprint) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0), e1 = es.eigenvectors().col(2);
  std::vector<Eigen::Vector2d> poly;
  const auto frame = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& normal,
                         const Eigen::Vector3d& e2) {
    const Eigen::Vector3d d = p - c;
    return Eigen::Vector3d(d.dot(e1), d.dot(e2), d.dot(normal));
  };
  // The normal turned to the side the breast stands out on: the surface over the base, within
  // the slab, lies mostly on that side.
  {
    const Eigen::Vector3d e2 = n.cross(e1);
    for (const auto& p : footprint) poly.push_back(frame(p, n, e2).head<2>());
    double side = 0.0;
    for (const auto& v : vertices) {
      const Eigen::Vector3d q = frame(v.cast<double>(), n, e2);
      if (std::abs(q.z()) < kSlabMm && inside(poly, q.head<2>())) side += q.z();
    }
    if (side < 0.0) {
      n = -n;
      for (auto& p : poly) p.y() = -p.y();  // e2 = n x e1 turns with n
    }
  }
  const Eigen::Vector3d e2 = n.cross(e1);
  BreastVolume out;
  out.normal = n;
  // The chest wall from the ring.
  std::vector<Eigen::Vector3d> local(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i)
    local[i] = frame(vertices[i].cast<double>(), n, e2);
  std::vector<std::vector<Eigen::Vector2d>> others;
  for (const auto& base : o.exclude) {
    if (base.size() < 3) continue;
    others.emplace_back();
    for (const auto& p : base) others.back().push_back(frame(p, n, e2).head<2>());
  }
  std::vector<std::size_t> ring;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Eigen::Vector3d& q = local[i];
    if (std::abs(q.z()) >= kSlabMm || inside(poly, q.head<2>())) continue;
    if (distance_to_boundary(poly, q.head<2>()) > o.ring_mm) continue;
    bool excluded = false;
    for (const auto& other : others) excluded = excluded || inside(other, q.head<2>());
    if (!excluded) ring.push_back(i);
  }
  Eigen::Matrix<double, 6, 1> w = Eigen::Matrix<double, 6, 1>::Zero();
  const auto wall = [&](double u, double v) { return basis(u, v).dot(w); };
  for (int round = 0;; ++round) {
    if (ring.size() < 6) {
      throw std::invalid_argument(
          "breast_volume: fewer than 6 surface points in the chest wall's ring");
    }
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (const std::size_t i : ring) {
      const auto b = basis(local[i].x(), local[i].y());
      ata += b * b.transpose();
      atb += b * local[i].z();
    }
    w = ata.ldlt().solve(atb);
    if (round == o.trim_rounds) break;
    std::vector<double> res;
    for (const std::size_t i : ring)
      res.push_back(std::abs(local[i].z() - wall(local[i].x(), local[i].y())));
    std::vector<double> sorted = res;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double limit = std::max(1.0, 3.0 * 1.4826 * sorted[sorted.size() / 2]);
    std::vector<std::size_t> kept;
    for (std::size_t k = 0; k < ring.size(); ++k)
      if (res[k] <= limit) kept.push_back(ring[k]);
    if (kept.size() == ring.size()) break;
    ring.swap(kept);
  }
  out.wall_points = ring.size();
  double sq = 0.0;
  for (const std::size_t i : ring)
    sq += std::pow(local[i].z() - wall(local[i].x(), local[i].y()), 2);
  out.wall_rms_mm = std::sqrt(sq / static_cast<double>(ring.size()));
  // The surface over the base as a height field: the outermost triangle over each cell centre.
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& p : poly) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double g = o.grid_mm;
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / g)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / g)) + 1;
  const double none = -std::numeric_limits<double>::infinity();
  std::vector<double> height(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), none);
  for (const auto& f : faces) {
    const Eigen::Vector3d& a = local[f[0]];
    const Eigen::Vector3d& b = local[f[1]];
    const Eigen::Vector3d& d = local[f[2]];
    if (std::abs(a.z()) >= kSlabMm || std::abs(b.z()) >= kSlabMm || std::abs(d.z()) >= kSlabMm)
      continue;
    const double det = (b.x() - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-12) continue;  // seen edge-on from the base
    const int x0 =
        std::max(0, static_cast<int>(std::floor((std::min({a.x(), b.x(), d.x()}) - lo.x()) / g)));
    const int x1 = std::min(
        nx - 1, static_cast<int>(std::ceil((std::max({a.x(), b.x(), d.x()}) - lo.x()) / g)));
    const int y0 =
        std::max(0, static_cast<int>(std::floor((std::min({a.y(), b.y(), d.y()}) - lo.y()) / g)));
    const int y1 = std::min(
        ny - 1, static_cast<int>(std::ceil((std::max({a.y(), b.y(), d.y()}) - lo.y()) / g)));
    for (int iy = y0; iy <= y1; ++iy) {
      for (int ix = x0; ix <= x1; ++ix) {
        const double u = lo.x() + (ix + 0.5) * g, v = lo.y() + (iy + 0.5) * g;
        const double s = ((u - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (v - a.y())) / det;
        const double t = ((b.x() - a.x()) * (v - a.y()) - (u - a.x()) * (b.y() - a.y())) / det;
        if (s < 0.0 || t < 0.0 || s + t > 1.0) continue;
        double& h = height[static_cast<std::size_t>(iy) * nx + ix];
        h = std::max(h, a.z() + s * (b.z() - a.z()) + t * (d.z() - a.z()));
      }
    }
  }
  std::size_t cells = 0, covered = 0;
  double best = none;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double u = lo.x() + (ix + 0.5) * g, v = lo.y() + (iy + 0.5) * g;
      if (!inside(poly, {u, v})) continue;
      ++cells;
      const double h = height[static_cast<std::size_t>(iy) * nx + ix];
      if (h == none) continue;
      ++covered;
      const double above = h - wall(u, v);
      out.volume_mm3 += std::max(0.0, above) * g * g;
      if (above > best) {
        best = above;
        out.apex = c + u * e1 + v * e2 + h * n;
        out.apex_height_mm = above;
      }
    }
  }
  out.covered_pct = cells ? 100.0 * static_cast<double>(covered) / static_cast<double>(cells) : 0.0;
  return out;
}

}  // namespace tb::eval
