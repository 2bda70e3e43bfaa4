#include "eval/breast_volume.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>

#include "eval/nearest.hpp"

namespace tb::eval {
namespace {

constexpr double kPi = 3.14159265358979323846;
// The surface counts within this distance of the circle: a breast stands out less, and the back
// of a closed scan lies farther behind.
constexpr double kSlabMm = 120.0;
// Without a chest curvature to fit (a flat chest, or a fit on the wrong side), the axis stands
// this far behind the base: the cylinder is then nearly the plane.
constexpr double kFlatRadiusMm = 1000.0;

using Poly = std::vector<Eigen::Vector2d>;

bool inside(const Poly& poly, const Eigen::Vector2d& p) {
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

// Inside the polygon or under it (an edge crosses the vertical through p above p): a breast's
// lower pole hangs over the chest below its base.
bool below_or_inside(const Poly& poly, const Eigen::Vector2d& p) {
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d& a = poly[i];
    const Eigen::Vector2d& b = poly[j];
    if ((a.x() > p.x()) == (b.x() > p.x())) continue;
    if (a.y() + (b.y() - a.y()) * (p.x() - a.x()) / (b.x() - a.x()) >= p.y()) return true;
  }
  return false;
}

double distance_to_boundary(const Poly& poly, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Eigen::Vector2d d = poly[i] - poly[j];
    const double t = std::clamp((p - poly[j]).dot(d) / std::max(d.squaredNorm(), 1e-12), 0.0, 1.0);
    best = std::min(best, (p - poly[j] - t * d).norm());
  }
  return best;
}

// Monomials t^i y^j, i + j <= degree, on coordinates scaled to about unit size.
Eigen::VectorXd basis(double t, double y, int degree) {
  const double a = t / 100.0, b = y / 100.0;
  Eigen::VectorXd out((degree + 1) * (degree + 2) / 2);
  int k = 0;
  for (int total = 0; total <= degree; ++total)
    for (int j = 0; j <= total; ++j) out[k++] = std::pow(a, total - j) * std::pow(b, j);
  return out;
}

// Kasa's algebraic circle fit: x² + z² + D x + E z + F = 0. Returns false when degenerate.
bool fit_circle(const std::vector<Eigen::Vector2d>& pts, Eigen::Vector2d& centre, double& radius) {
  if (pts.size() < 3) return false;
  Eigen::MatrixXd A(static_cast<Eigen::Index>(pts.size()), 3);
  Eigen::VectorXd b(static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    A.row(k) << pts[i].x(), pts[i].y(), 1.0;
    b[k] = -pts[i].squaredNorm();
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  if (qr.rank() < 3) return false;
  const Eigen::Vector3d s = qr.solve(b);
  centre = -0.5 * s.head<2>();
  const double r2 = centre.squaredNorm() - s[2];
  if (!(r2 > 0.0) || !std::isfinite(r2)) return false;
  radius = std::sqrt(r2);
  return true;
}

// The threshold of a trimmed fit: 3 robust standard deviations (1.4826 MAD), at least 1 mm.
double trim_limit(std::vector<double> residuals) {
  if (residuals.empty()) return std::numeric_limits<double>::infinity();
  const auto mid = residuals.begin() + static_cast<long>(residuals.size() / 2);
  std::nth_element(residuals.begin(), mid, residuals.end());
  return std::max(1.0, 3.0 * 1.4826 * *mid);
}

struct Cylinder {
  Eigen::Vector3d axis_point, up, out, side;  // out: towards the base; side = up x out
  double radius = kFlatRadiusMm;
  // (t, y, r): arc length at `radius` from the base's direction, height, distance from the axis.
  Eigen::Vector3d coords(const Eigen::Vector3d& p, double* theta = nullptr) const {
    const Eigen::Vector3d d = p - axis_point;
    const double x = d.dot(side), z = d.dot(out);
    const double th = std::atan2(x, z);
    if (theta) *theta = th;
    return {radius * th, d.dot(up), std::hypot(x, z)};
  }
  Eigen::Vector3d point(double t, double y, double r) const {
    const double th = t / radius;
    return axis_point + y * up + r * (std::sin(th) * side + std::cos(th) * out);
  }
};

// The frame: `up`, the base's centre and the axis behind it, the circle seen from above through
// the bases (this one and the others, which span the chest from side to side).
Cylinder fit_cylinder(const std::vector<Eigen::Vector3f>& vertices,
                      const std::vector<Eigen::Vector3d>& footprint,
                      const std::vector<Eigen::Vector3d>& base, const BreastVolumeOptions& o) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : footprint) c += p;
  c /= static_cast<double>(footprint.size());
  // The base's plane (PCA), its normal turned to the side the breast stands out on: the surface
  // over the base lies mostly on that side.
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : footprint) cov += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Vector3d n = es.eigenvectors().col(0);
  const Eigen::Vector3d e1 = es.eigenvectors().col(2), e2 = n.cross(e1);
  Poly plane_poly;
  for (const auto& p : footprint) plane_poly.emplace_back((p - c).dot(e1), (p - c).dot(e2));
  double side_sum = 0.0;
  for (const auto& v : vertices) {
    const Eigen::Vector3d d = v.cast<double>() - c;
    const double h = d.dot(n);
    if (std::abs(h) < kSlabMm && inside(plane_poly, {d.dot(e1), d.dot(e2)})) side_sum += h;
  }
  if (side_sum < 0.0) n = -n;
  Cylinder cyl;
  cyl.up = o.up.normalized();
  cyl.out = n - n.dot(cyl.up) * cyl.up;
  if (cyl.out.norm() < 0.2)
    throw std::invalid_argument("breast_volume: up lies along the base's normal");
  cyl.out.normalize();
  cyl.side = cyl.up.cross(cyl.out);
  std::vector<Eigen::Vector2d> seen;
  const auto add = [&](const Eigen::Vector3d& p) {
    seen.emplace_back((p - c).dot(cyl.side), (p - c).dot(cyl.out));
  };
  for (const auto& p : base) add(p);
  for (const auto& other : o.exclude)
    for (const auto& p : other) add(p);
  Eigen::Vector2d centre;
  double radius = 0.0;
  if (!fit_circle(seen, centre, radius) || centre.y() >= 0.0 || radius >= 3.0 * kFlatRadiusMm) {
    centre = Eigen::Vector2d(0.0, -kFlatRadiusMm);
    radius = kFlatRadiusMm;
  }
  cyl.axis_point = c + centre.x() * cyl.side + centre.y() * cyl.out;
  cyl.radius = radius;
  cyl.out = (-centre.x() * cyl.side - centre.y() * cyl.out).normalized();
  cyl.side = cyl.up.cross(cyl.out);
  return cyl;
}

// Least squares of r on `basis` (N terms; Eigen::Dynamic: `terms`) over the ring points `keep`
// marks and the base, which weighs `base_weight` times the kept ring, trimmed `trim_rounds`
// times at trim_limit; `keep` ends as the ring points kept.
template <int N, typename Basis>
Eigen::Matrix<double, N, 1> trimmed_fit(const std::vector<Eigen::Vector3d>& ring,
                                        const std::vector<Eigen::Vector3d>& base,
                                        const Basis& basis, int terms, const BreastVolumeOptions& o,
                                        std::vector<char>& keep) {
  using Vec = Eigen::Matrix<double, N, 1>;
  using Mat = Eigen::Matrix<double, N, N>;
  Vec w = Vec::Zero(terms);
  const auto residual = [&](const Eigen::Vector3d& q) { return std::abs(q.z() - basis(q).dot(w)); };
  for (int round = 0; round <= o.trim_rounds; ++round) {
    Mat ata = Mat::Zero(terms, terms);
    Vec atb = Vec::Zero(terms);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < ring.size(); ++k) {
      if (!keep[k]) continue;
      const Vec b = basis(ring[k]);
      ata += b * b.transpose();
      atb += b * ring[k].z();
      ++kept;
    }
    const double wb = o.base_weight * static_cast<double>(kept) / static_cast<double>(base.size());
    for (const auto& q : base) {
      const Vec b = basis(q);
      ata += wb * b * b.transpose();
      atb += wb * b * q.z();
    }
    w = ata.ldlt().solve(atb);
    std::vector<double> res;
    for (std::size_t k = 0; k < ring.size(); ++k)
      if (keep[k]) res.push_back(residual(ring[k]));
    const double limit = trim_limit(res);
    for (std::size_t k = 0; k < ring.size(); ++k)
      if (keep[k] && residual(ring[k]) > limit) keep[k] = 0;
  }
  return w;
}

// The wall r(t, y) as one polynomial over the ring and the base, trimmed.
Eigen::VectorXd fit_polynomial(const std::vector<Eigen::Vector3d>& ring,
                               const std::vector<Eigen::Vector3d>& base,
                               const BreastVolumeOptions& o) {
  std::vector<char> keep(ring.size(), 1);
  return trimmed_fit<Eigen::Dynamic>(
      ring, base, [&](const Eigen::Vector3d& q) { return basis(q.x(), q.y(), o.wall_degree); },
      (o.wall_degree + 1) * (o.wall_degree + 2) / 2, o, keep);
}

// A row's cubic r(t) = a + b u + c u² + d u³, u = t / 100 mm.
double cubic_at(const Eigen::Vector4d& c, double t) {
  const double u = t / 100.0;
  return c[0] + u * (c[1] + u * (c[2] + u * c[3]));
}

// The base points of a row nearest each side (least and greatest t); `base` is not empty.
std::pair<const Eigen::Vector3d*, const Eigen::Vector3d*> row_edges(
    const std::vector<Eigen::Vector3d>& base) {
  const Eigen::Vector3d* lo = &base[0];
  const Eigen::Vector3d* hi = &base[0];
  for (const auto& q : base) {
    if (q.x() < lo->x()) lo = &q;
    if (q.x() > hi->x()) hi = &q;
  }
  return {lo, hi};
}

// One row's wall r(t) = a + b t + c t² + d t³ (+ e (y - row), the band's slope), or nothing
// when the ring does not hold the chest on both sides of the base there. `ring` and `base` are
// the points within the band; `used` receives the ring points the fit kept.
std::optional<Eigen::Vector4d> fit_row(const std::vector<Eigen::Vector3d>& ring,
                                       const std::vector<Eigen::Vector3d>& base, double row_y,
                                       const BreastVolumeOptions& o, std::vector<char>& used) {
  used.assign(ring.size(), 0);
  if (base.size() < 2) return std::nullopt;
  const auto [lo, hi] = row_edges(base);
  // The chest beside the base continues from the base's edge: a point farther from the edge's
  // radius than the cone |dr| <= 3 mm + 0.7 |dt| is something else (an arm hanging beside the
  // breast, or a model's bridge to it).
  std::size_t left = 0, right = 0;
  for (std::size_t k = 0; k < ring.size(); ++k) {
    const Eigen::Vector3d& q = ring[k];
    const Eigen::Vector3d& e = q.x() < lo->x() ? *lo : *hi;
    used[k] = std::abs(q.z() - e.z()) <= 3.0 + 0.7 * std::abs(q.x() - e.x());
    if (!used[k]) continue;
    left += q.x() < lo->x();
    right += q.x() > hi->x();
  }
  if (left < 4 || right < 4) return std::nullopt;
  using Vec5 = Eigen::Matrix<double, 5, 1>;
  const auto row_basis = [&](const Eigen::Vector3d& q) {
    const double t = q.x() / 100.0;
    Vec5 b;
    b << 1.0, t, t * t, t * t * t, (q.y() - row_y) / 100.0;
    return b;
  };
  const Vec5 cf = trimmed_fit<5>(ring, base, row_basis, 5, o, used);
  return Eigen::Vector4d(cf.head<4>());
}

// The nipple: the sharpest peak of the surface among `candidates` (vertex indices), each
// judged by a quadric fitted (least squares) to the vertices within `reach` in the frame of
// their principal plane; its sharpness is its weaker curvature (minus the larger eigenvalue of
// the quadric's Hessian, the normal turned away from the axis), times `standing` (how far it
// stands out of the wall, as a fraction of the apex's). A nipple curves both ways, tightly, at
// the front of the breast; the dome curves gently, a crease or a ridge one way only, and a depth
// sensor's terraces on the slanted upper pole can curve as sharply but stand low. A candidate's
// score is the mean sharpness of its `consensus` nearest judged candidates, and the nipple their
// mean position: a nipple is a few millimetres across, so its neighbours agree, where a depth
// sensor's noise can make one point of a scattered cloud look sharp alone (or stand off the
// surface). A fixed count, not a radius: a lone point would otherwise be judged by itself.
Eigen::Vector3d sharpest_peak(const std::vector<Eigen::Vector3f>& vertices,
                              const std::vector<std::size_t>& near,
                              const std::vector<std::size_t>& candidates,
                              const std::vector<double>& standing, const Cylinder& cyl,
                              double reach, std::size_t consensus,
                              const Eigen::Vector3d& fallback) {
  std::vector<Eigen::Vector3f> near_points;
  for (const std::size_t i : near) near_points.push_back(vertices[i]);
  if (near_points.empty()) return fallback;
  const NearestNeighbors index(near_points);
  std::vector<Eigen::Vector3f> judged;
  std::vector<double> sharpness;
  std::vector<std::size_t> found;
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const std::size_t i = candidates[c];
    const Eigen::Vector3d p = vertices[i].cast<double>();
    found.clear();
    for (const auto& hit : index.within(vertices[i], static_cast<float>(reach)))
      found.push_back(near[hit.first]);
    if (found.size() < 12) continue;
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const std::size_t j : found) m += vertices[j].cast<double>() - p;
    m /= static_cast<double>(found.size());
    Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
    for (const std::size_t j : found) {
      const Eigen::Vector3d d = vertices[j].cast<double>() - p - m;
      C += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> pca(C);
    Eigen::Vector3d nrm = pca.eigenvectors().col(0);
    // At a hole's or the surface's edge the neighbours lie to one side: no peak to judge.
    if ((m - m.dot(nrm) * nrm).norm() > 0.25 * reach) continue;
    const Eigen::Vector3d radial = p - cyl.axis_point - (p - cyl.axis_point).dot(cyl.up) * cyl.up;
    if (nrm.dot(radial) < 0.0) nrm = -nrm;
    const Eigen::Vector3d a1 = pca.eigenvectors().col(2), a2 = nrm.cross(a1);
    Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> atb = Eigen::Matrix<double, 6, 1>::Zero();
    for (const std::size_t j : found) {
      const Eigen::Vector3d d = vertices[j].cast<double>() - p;
      const double x = d.dot(a1), y = d.dot(a2);
      Eigen::Matrix<double, 6, 1> row;
      row << x * x, x * y, y * y, x, y, 1.0;
      ata += row * row.transpose();
      atb += row * d.dot(nrm);
    }
    const Eigen::Matrix<double, 6, 1> q = ata.ldlt().solve(atb);
    const double hxx = 2.0 * q[0], hxy = q[1], hyy = 2.0 * q[2];
    const double larger =
        0.5 * (hxx + hyy) + std::sqrt(0.25 * (hxx - hyy) * (hxx - hyy) + hxy * hxy);
    judged.push_back(vertices[i]);
    sharpness.push_back(-larger * standing[c]);
  }
  if (judged.empty()) return fallback;
  const NearestNeighbors among(judged);
  double sharpest = -std::numeric_limits<double>::infinity();
  Eigen::Vector3d best = fallback;
  for (std::size_t k = 0; k < judged.size(); ++k) {
    double sum = 0.0;
    Eigen::Vector3d at = Eigen::Vector3d::Zero();
    const auto hits = among.knn(judged[k], consensus);
    for (const std::size_t h : hits) {
      sum += sharpness[h];
      at += judged[h].cast<double>();
    }
    const double score = sum / static_cast<double>(hits.size());
    if (score > sharpest) {
      sharpest = score;
      best = at / static_cast<double>(hits.size());
    }
  }
  return best;
}

}  // namespace

BreastVolume breast_volume(const std::vector<Eigen::Vector3f>& vertices,
                           const std::vector<Eigen::Vector3i>& faces,
                           const std::vector<Eigen::Vector3d>& footprint,
                           const BreastVolumeOptions& o) {
  if (footprint.size() < 3) throw std::invalid_argument("breast_volume: the base needs 3 points");
  if (faces.empty()) throw std::invalid_argument("breast_volume: the surface has no triangles");
  if (!(o.grid_mm > 0.0) || !(o.ring_mm > 0.0) || !(o.nipple_scale_mm > 0.0) ||
      o.nipple_consensus < 1 || !(o.slice_band_mm > 0.0))
    throw std::invalid_argument(
        "breast_volume: grid_mm, ring_mm, slice_band_mm, nipple_scale_mm and nipple_consensus "
        "must be positive");
  if (!(o.nipple_inset_mm >= 0.0))
    throw std::invalid_argument("breast_volume: nipple_inset_mm must not be negative");
  if (o.wall_degree < 1 || o.wall_degree > 4)
    throw std::invalid_argument("breast_volume: wall_degree must be 1 to 4");
  if (!(o.up.norm() > 0.0)) throw std::invalid_argument("breast_volume: up is a zero vector");
  // The base resampled every millimetre along its curve: it lies on the chest wall (it is where
  // the breast meets the chest), all around the breast.
  std::vector<Eigen::Vector3d> base;
  for (std::size_t i = 0; i < footprint.size(); ++i) {
    const Eigen::Vector3d& p = footprint[i];
    const Eigen::Vector3d& q = footprint[(i + 1) % footprint.size()];
    const int steps = std::max(1, static_cast<int>(std::ceil((q - p).norm())));
    for (int k = 0; k < steps; ++k) base.push_back(p + (q - p) * (static_cast<double>(k) / steps));
  }
  const Cylinder cyl = fit_cylinder(vertices, footprint, base, o);
  BreastVolume out;
  out.normal = cyl.out;
  out.axis_radius_mm = cyl.radius;
  // Everything in (t, y, r); the front half about the axis only.
  std::vector<Eigen::Vector3d> local(vertices.size());
  std::vector<char> front(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    double th = 0.0;
    local[i] = cyl.coords(vertices[i].cast<double>(), &th);
    front[i] = std::abs(th) < 0.5 * kPi && std::abs(local[i].z() - cyl.radius) < kSlabMm;
  }
  const auto to_poly = [&](const std::vector<Eigen::Vector3d>& pts) {
    Poly poly;
    for (const auto& p : pts) poly.push_back(cyl.coords(p).head<2>());
    return poly;
  };
  const Poly poly = to_poly(footprint);
  std::vector<Eigen::Vector3d> base_local;
  for (const auto& p : base) base_local.push_back(cyl.coords(p));
  double y_min = poly[0].y(), y_max = y_min;
  for (const auto& q : poly) {
    y_min = std::min(y_min, q.y());
    y_max = std::max(y_max, q.y());
  }
  // The ring: the chest beside the base (within its heights), not under or on either base.
  std::vector<Poly> shadows = {poly};
  for (const auto& other : o.exclude)
    if (other.size() >= 3) shadows.push_back(to_poly(other));
  std::vector<Eigen::Vector3d> ring;
  for (std::size_t i = 0; i < local.size(); ++i) {
    const Eigen::Vector2d q = local[i].head<2>();
    if (!front[i] || q.y() < y_min || q.y() > y_max || distance_to_boundary(poly, q) > o.ring_mm)
      continue;
    bool excluded = false;
    for (const auto& shadow : shadows) excluded = excluded || below_or_inside(shadow, q);
    if (!excluded) ring.push_back(local[i]);
  }
  const int terms = (o.wall_degree + 1) * (o.wall_degree + 2) / 2;
  if (ring.size() < static_cast<std::size_t>(2 * terms)) {
    throw std::invalid_argument("breast_volume: " + std::to_string(ring.size()) +
                                " surface points in the chest wall's ring, too few to fit it");
  }
  const double g = o.grid_mm;
  // The surface over the base: the outermost triangle along each cell's ray.
  Eigen::Vector2d lo = poly[0], hi = poly[0];
  for (const auto& p : poly) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const int nx = static_cast<int>(std::ceil((hi.x() - lo.x()) / g)) + 1;
  const int ny = static_cast<int>(std::ceil((hi.y() - lo.y()) / g)) + 1;
  const auto cell = [&](int ix, int iy) { return static_cast<std::size_t>(iy) * nx + ix; };
  const double none = -std::numeric_limits<double>::infinity();
  std::vector<double> radius(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny), none);
  for (const auto& f : faces) {
    if (!front[f[0]] || !front[f[1]] || !front[f[2]]) continue;
    const Eigen::Vector3d& a = local[f[0]];
    const Eigen::Vector3d& b = local[f[1]];
    const Eigen::Vector3d& d = local[f[2]];
    const double det = (b.x() - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (b.y() - a.y());
    if (std::abs(det) < 1e-12) continue;  // seen edge-on from the axis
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
        const double t = lo.x() + (ix + 0.5) * g, y = lo.y() + (iy + 0.5) * g;
        const double s = ((t - a.x()) * (d.y() - a.y()) - (d.x() - a.x()) * (y - a.y())) / det;
        const double u = ((b.x() - a.x()) * (y - a.y()) - (t - a.x()) * (b.y() - a.y())) / det;
        if (s < 0.0 || u < 0.0 || s + u > 1.0) continue;
        double& r = radius[cell(ix, iy)];
        r = std::max(r, a.z() + s * (b.z() - a.z()) + u * (d.z() - a.z()));
      }
    }
  }
  // The base as the surface sees it: a model's surface can stand off the reference's by a
  // millimetre or two all over (its registration, the sensor's bias), and a wall through the
  // given base would count that offset over the whole base as volume. The base's radii move by
  // the surface's median offset from them where it lies within 8 mm (beyond, a lower pole hangs
  // over the fold).
  {
    std::vector<double> offsets;
    for (const auto& q : base_local) {
      const int ix = static_cast<int>(std::floor((q.x() - lo.x()) / g));
      const int iy = static_cast<int>(std::floor((q.y() - lo.y()) / g));
      if (ix < 0 || iy < 0 || ix >= nx || iy >= ny) continue;
      const double r = radius[cell(ix, iy)];
      if (r != none && std::abs(r - q.z()) < 8.0) offsets.push_back(r - q.z());
    }
    if (!offsets.empty()) {
      const auto mid = offsets.begin() + static_cast<long>(offsets.size() / 2);
      std::nth_element(offsets.begin(), mid, offsets.end());
      out.base_offset_mm = *mid;
      for (auto& q : base_local) q.z() += *mid;
    }
  }
  const Eigen::VectorXd w = fit_polynomial(ring, base_local, o);
  // The wall per horizontal slice, where the ring holds the chest on both sides of the base;
  // the polynomial elsewhere.
  const int rows = static_cast<int>(std::ceil((y_max - y_min) / g)) + 1;
  const auto row_of = [&](double y) { return static_cast<int>(std::floor((y - y_min) / g)); };
  std::vector<std::optional<Eigen::Vector4d>> slice(static_cast<std::size_t>(rows));
  double sq = 0.0;
  std::size_t fitted = 0;
  if (o.slices) {
    std::vector<std::vector<Eigen::Vector3d>> ring_rows(static_cast<std::size_t>(rows));
    std::vector<std::vector<Eigen::Vector3d>> base_rows(static_cast<std::size_t>(rows));
    const auto spread = [&](const Eigen::Vector3d& q, auto& by_row) {
      const int r0 = std::max(0, row_of(q.y() - o.slice_band_mm));
      const int r1 = std::min(rows - 1, row_of(q.y() + o.slice_band_mm));
      for (int r = r0; r <= r1; ++r) by_row[static_cast<std::size_t>(r)].push_back(q);
    };
    for (const auto& q : ring) spread(q, ring_rows);
    for (const auto& q : base_local) spread(q, base_rows);
    std::vector<char> used;
    for (int r = 0; r < rows; ++r) {
      const double row_y = y_min + (r + 0.5) * g;
      const auto& pts = ring_rows[static_cast<std::size_t>(r)];
      auto& s = slice[static_cast<std::size_t>(r)];
      s = fit_row(pts, base_rows[static_cast<std::size_t>(r)], row_y, o, used);
      if (!s) continue;
      for (std::size_t k = 0; k < pts.size(); ++k) {
        if (!used[k] || row_of(pts[k].y()) != r) continue;  // each point in its own row once
        sq += std::pow(pts[k].z() - cubic_at(*s, pts[k].x()), 2);
        ++fitted;
      }
    }
    // A row without the chest on both sides (an arm against the breast, the base's top and
    // bottom) takes its nearest fitted rows' shape, interpolated between them, moved to pass
    // through its own base edges.
    const std::vector<std::optional<Eigen::Vector4d>> fitted_rows = slice;
    for (int r = 0; r < rows; ++r) {
      const auto k = static_cast<std::size_t>(r);
      if (fitted_rows[k]) continue;
      int below = r - 1, above = r + 1;
      while (below >= 0 && !fitted_rows[static_cast<std::size_t>(below)]) --below;
      while (above < rows && !fitted_rows[static_cast<std::size_t>(above)]) ++above;
      if (below < 0 && above >= rows) break;  // no row fitted: the polynomial everywhere
      Eigen::Vector4d c;
      if (below < 0) {
        c = *fitted_rows[static_cast<std::size_t>(above)];
      } else if (above >= rows) {
        c = *fitted_rows[static_cast<std::size_t>(below)];
      } else {
        const double mix = static_cast<double>(r - below) / static_cast<double>(above - below);
        c = (1.0 - mix) * *fitted_rows[static_cast<std::size_t>(below)] +
            mix * *fitted_rows[static_cast<std::size_t>(above)];
      }
      const auto& bpts = base_rows[k];
      if (!bpts.empty()) {
        const auto [lo_e, hi_e] = row_edges(bpts);
        const double e0 = lo_e->z() - cubic_at(c, lo_e->x());
        const double e1 = hi_e->z() - cubic_at(c, hi_e->x());
        const double span = hi_e->x() - lo_e->x();
        const double slope = span > 1.0 ? (e1 - e0) / span : 0.0;  // per mm of t
        c[0] += e0 - slope * lo_e->x();
        c[1] += 100.0 * slope;
      }
      slice[k] = c;
    }
  }
  const auto wall = [&](double t, double y) {
    const int r = row_of(y);
    if (r >= 0 && r < rows && slice[static_cast<std::size_t>(r)]) {
      return cubic_at(*slice[static_cast<std::size_t>(r)], t);
    }
    return basis(t, y, o.wall_degree).dot(w);
  };
  for (const auto& q : ring) {
    const int r = row_of(q.y());
    if (r >= 0 && r < rows && slice[static_cast<std::size_t>(r)]) continue;
    sq += std::pow(q.z() - wall(q.x(), q.y()), 2);
    ++fitted;
  }
  out.wall_points = fitted;
  out.wall_rms_mm = fitted ? std::sqrt(sq / static_cast<double>(fitted)) : 0.0;
  // The volume, the integral of (r² - r_wall²) / 2 dθ dy where the surface stands out, and the
  // apex.
  std::size_t cells = 0, covered = 0;
  const double dtheta = g / cyl.radius;
  std::size_t apex = 0;
  double best = none;
  for (int iy = 0; iy < ny; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double t = lo.x() + (ix + 0.5) * g, y = lo.y() + (iy + 0.5) * g;
      if (!inside(poly, {t, y})) continue;
      ++cells;
      const double r = radius[cell(ix, iy)];
      if (r == none) continue;
      ++covered;
      const double rw = wall(t, y);
      if (r > rw) out.volume_mm3 += 0.5 * (r * r - rw * rw) * dtheta * g;
      if (r - rw > best) {
        best = r - rw;
        apex = cell(ix, iy);
      }
    }
  }
  out.covered_pct = cells ? 100.0 * static_cast<double>(covered) / static_cast<double>(cells) : 0.0;
  if (best == none) return out;
  out.apex = cyl.point(lo.x() + (static_cast<int>(apex % nx) + 0.5) * g,
                       lo.y() + (static_cast<int>(apex / nx) + 0.5) * g, radius[apex]);
  out.apex_height_mm = best;
  // The lowest point of the breast: the lowest cell standing out of the wall by 3 mm.
  out.lowest = out.apex;
  for (int iy = 0; iy < ny && out.lowest == out.apex; ++iy) {
    for (int ix = 0; ix < nx; ++ix) {
      const double t = lo.x() + (ix + 0.5) * g, y = lo.y() + (iy + 0.5) * g;
      const double r = radius[cell(ix, iy)];
      if (r == none || !inside(poly, {t, y}) || r - wall(t, y) < 3.0) continue;
      out.lowest = cyl.point(t, y, r);
      break;
    }
  }
  // The nipple among the surface's vertices, or the denser points given, at least
  // `nipple_inset_mm` inside the base and standing at least half the crest's height out of the
  // wall, the crest being the highest such point: not the apex, which an arm or a mesh's bridge
  // to it can make at the base's edge, and which on a ptotic breast is the lower pole, the nipple
  // well below it.
  const std::vector<Eigen::Vector3f>& peaks = o.peak_points ? *o.peak_points : vertices;
  std::vector<std::size_t> near, over;
  std::vector<double> height, edge;
  for (std::size_t i = 0; i < peaks.size(); ++i) {
    double th = 0.0;
    const Eigen::Vector3d q = o.peak_points ? cyl.coords(peaks[i].cast<double>(), &th) : local[i];
    if (o.peak_points ? std::abs(th) >= 0.5 * kPi : !front[i]) continue;
    const bool in = inside(poly, q.head<2>());
    const double e = distance_to_boundary(poly, q.head<2>());
    if (in || e < o.nipple_scale_mm) near.push_back(i);
    if (!in) continue;
    over.push_back(i);
    height.push_back(q.z() - wall(q.x(), q.y()));
    edge.push_back(e);
  }
  // A base too small for the inset keeps at least its inner half.
  double inset = o.nipple_inset_mm, crest = 0.0;
  if (!edge.empty()) inset = std::min(inset, 0.5 * *std::max_element(edge.begin(), edge.end()));
  for (std::size_t k = 0; k < over.size(); ++k)
    if (edge[k] >= inset) crest = std::max(crest, height[k]);
  std::vector<std::size_t> candidates;
  std::vector<double> standing;
  for (std::size_t k = 0; k < over.size(); ++k) {
    const double h = crest > 0.0 ? height[k] / crest : 0.0;
    if (edge[k] >= inset && h >= 0.5) {
      candidates.push_back(over[k]);
      standing.push_back(h);
    }
  }
  out.nipple = sharpest_peak(peaks, near, candidates, standing, cyl, o.nipple_scale_mm,
                             o.nipple_consensus, out.apex);
  return out;
}

}  // namespace tb::eval
