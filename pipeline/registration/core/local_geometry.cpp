#include "pipeline/registration/core/local_geometry.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "pipeline/registration/core/icp_core.hpp"

namespace tb::reg::core {
namespace {

// The first and second moments of points about a point `at` of theirs (small offsets: one pass
// without losing precision to the cloud's distance from the origin).
struct Moments {
  std::size_t n = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();
  void add(const Eigen::Vector3f& offset) {
    const Eigen::Vector3d d = offset.cast<double>();
    ++n;
    sum += d;
    outer.noalias() += d * d.transpose();
  }
};

// The PCA normal at `at` (towards the camera at the origin) of the points with moments `m`
// about it, Segal's plane covariance there (variance epsilon along the normal, 1 in the plane),
// and the fitted plane's offset from `at` along the normal (where the plane through the points'
// centroid lies). False (zero normal) with fewer than 3 points.
bool plane_of(const Moments& m, const Eigen::Vector3f& at, double epsilon, Eigen::Vector3d& normal,
              Eigen::Matrix3d* covariance, double* offset) {
  normal.setZero();
  if (offset) *offset = 0.0;
  if (m.n < 3) return false;
  const Eigen::Vector3d mean = m.sum / static_cast<double>(m.n);
  const Eigen::Matrix3d C = m.outer - static_cast<double>(m.n) * mean * mean.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(C);  // closed form for 3 x 3: several times faster than the iterative solver
  normal = es.eigenvectors().col(0);
  if (normal.dot(at.cast<double>()) > 0.0) normal = -normal;
  if (offset) *offset = normal.dot(mean);
  if (covariance) {
    const Eigen::Matrix3d E = es.eigenvectors();
    *covariance = E * Eigen::Vector3d(epsilon, 1.0, 1.0).asDiagonal() * E.transpose();
  }
  return true;
}

// plane_of the `got` points points[idx[..]] about `at`.
template <typename Index>
bool pca_of(const std::vector<Eigen::Vector3f>& points, const Index* idx, std::size_t got,
            const Eigen::Vector3f& at, double epsilon, Eigen::Vector3d& normal,
            Eigen::Matrix3d* covariance, double* offset = nullptr) {
  Moments m;
  for (std::size_t j = 0; j < got; ++j) m.add(points[static_cast<std::size_t>(idx[j])] - at);
  return plane_of(m, at, epsilon, normal, covariance, offset);
}

bool pca_at(const eval::NearestNeighbors& tree, const std::vector<Eigen::Vector3f>& points,
            std::size_t i, std::size_t k, double epsilon, std::size_t* idx, float* d2,
            Eigen::Vector3d& normal, Eigen::Matrix3d* covariance, double* offset) {
  const std::size_t got = tree.knn(points[i], k, idx, d2);
  return pca_of(points, idx, got, points[i], epsilon, normal, covariance, offset);
}

}  // namespace

namespace detail {

void normals_of(const eval::NearestNeighbors& tree, const std::vector<Eigen::Vector3f>& points,
                const std::vector<std::size_t>& which, int k, double epsilon,
                std::vector<Eigen::Vector3d>& normals, std::vector<Eigen::Matrix3d>* covariances,
                std::vector<double>* offsets) {
  const auto kk = static_cast<std::size_t>(std::max(3, k));
  const auto n = static_cast<long>(which.size());
#pragma omp parallel
  {
    std::vector<std::size_t> idx(kk);
    std::vector<float> d2(kk);
#pragma omp for schedule(static, 256)
    for (long w = 0; w < n; ++w) {
      const std::size_t i = which[static_cast<std::size_t>(w)];
      pca_at(tree, points, i, kk, epsilon, idx.data(), d2.data(), normals[i],
             covariances ? &(*covariances)[i] : nullptr, offsets ? &(*offsets)[i] : nullptr);
    }
  }
}

// A cloud's grid as a pixel -> point index map (-1: no point there).
std::vector<std::int32_t> pixel_map(const cloud::ViewCloud& c) {
  std::vector<std::int32_t> map(
      static_cast<std::size_t>(c.grid.width) * static_cast<std::size_t>(c.grid.height), -1);
  for (std::size_t i = 0; i < c.pixels.size(); ++i) {
    const auto px = c.pixels[i];
    if (px >= 0 && static_cast<std::size_t>(px) < map.size())
      map[static_cast<std::size_t>(px)] = static_cast<std::int32_t>(i);
  }
  return map;
}

// grid_normals on a pixel map already made (the projective matcher's).
std::vector<Eigen::Vector3d> grid_normals_on(const cloud::ViewCloud& c,
                                             const std::vector<std::int32_t>& map,
                                             std::vector<Eigen::Matrix3d>* covariances,
                                             double covariance_epsilon) {
  std::vector<Eigen::Vector3d> normals(c.size(), Eigen::Vector3d::Zero());
  if (covariances) covariances->assign(c.size(), Eigen::Matrix3d::Identity());
  if (!c.has_grid()) return normals;
  const int W = c.grid.width, H = c.grid.height;
  // The nearest present neighbour at offsets 1, 2 along (dx, dy) of pixel (x, y); -1: none.
  const auto neighbour = [&](int x, int y, int dx, int dy) -> long {
    for (int s = 1; s <= 2; ++s) {
      const int xx = x + s * dx, yy = y + s * dy;
      if (xx < 0 || yy < 0 || xx >= W || yy >= H) return -1;
      const std::int32_t j = map[static_cast<std::size_t>(yy * W + xx)];
      if (j >= 0) return j;
    }
    return -1;
  };
  const auto n = static_cast<long>(c.size());
#pragma omp parallel for schedule(static, 1024)
  for (long i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const int x = c.pixels[k] % W, y = c.pixels[k] / W;
    const Eigen::Vector3d p = c.points[k].cast<double>();
    const long l = neighbour(x, y, -1, 0), r = neighbour(x, y, 1, 0);
    const long u = neighbour(x, y, 0, -1), d = neighbour(x, y, 0, 1);
    if ((l < 0 && r < 0) || (u < 0 && d < 0)) continue;
    const auto at = [&](long j) { return c.points[static_cast<std::size_t>(j)].cast<double>(); };
    // Central differences where both sides exist, one-sided otherwise.
    const Eigen::Vector3d dx = (r >= 0 ? at(r) : p) - (l >= 0 ? at(l) : p);
    const Eigen::Vector3d dy = (d >= 0 ? at(d) : p) - (u >= 0 ? at(u) : p);
    Eigen::Vector3d nrm = dx.cross(dy);
    if (!(nrm.squaredNorm() > 1e-18)) continue;
    nrm.normalize();
    if (nrm.dot(p) > 0.0) nrm = -nrm;  // towards the camera at the origin
    normals[k] = nrm;
    if (covariances) {
      (*covariances)[k] =
          Eigen::Matrix3d::Identity() - (1.0 - covariance_epsilon) * nrm * nrm.transpose();
    }
  }
  return normals;
}

// The PCA normal (and covariance) of every grid point from the present pixels within `radius`
// pixels of its own that lie within kGridPcaReachMm of it in 3D (a depth step is no neighbour):
// the kNN normal's quality without a tree, all at once.
constexpr float kGridPcaReachMm = 15.0f;
// grid_pca_normals_on for the points `which` (null: every point), into `normals` (and
// `covariances`), which are sized to the cloud; the other entries are left as they are.
void grid_pca_into(const cloud::ViewCloud& c, const std::vector<std::int32_t>& map, int radius,
                   double covariance_epsilon, const std::vector<std::size_t>* which,
                   std::vector<Eigen::Vector3d>& normals, std::vector<Eigen::Matrix3d>* covariances,
                   std::vector<double>* offsets) {
  if (!c.has_grid()) return;
  const int W = c.grid.width, H = c.grid.height;
  const auto n = static_cast<long>(which ? which->size() : c.size());
#pragma omp parallel for schedule(static, 256)
  for (long i = 0; i < n; ++i) {
    const auto k = which ? (*which)[static_cast<std::size_t>(i)] : static_cast<std::size_t>(i);
    const int x = c.pixels[k] % W, y = c.pixels[k] / W;
    Moments m;
    for (int yy = std::max(0, y - radius); yy <= std::min(H - 1, y + radius); ++yy) {
      for (int xx = std::max(0, x - radius); xx <= std::min(W - 1, x + radius); ++xx) {
        const std::int32_t j = map[static_cast<std::size_t>(yy * W + xx)];
        if (j < 0) continue;
        const Eigen::Vector3f d = c.points[static_cast<std::size_t>(j)] - c.points[k];
        if (d.squaredNorm() <= kGridPcaReachMm * kGridPcaReachMm) m.add(d);
      }
    }
    plane_of(m, c.points[k], covariance_epsilon, normals[k],
             covariances ? &(*covariances)[k] : nullptr, offsets ? &(*offsets)[k] : nullptr);
  }
}

// `which`: only those points (the others keep a zero normal); null: every point.
std::vector<Eigen::Vector3d> grid_pca_normals_on(const cloud::ViewCloud& c,
                                                 const std::vector<std::int32_t>& map, int radius,
                                                 std::vector<Eigen::Matrix3d>* covariances,
                                                 double covariance_epsilon,
                                                 const std::vector<std::size_t>* which) {
  std::vector<Eigen::Vector3d> normals(c.size(), Eigen::Vector3d::Zero());
  if (covariances) covariances->assign(c.size(), Eigen::Matrix3d::Identity());
  grid_pca_into(c, map, radius, covariance_epsilon, which, normals, covariances);
  return normals;
}

}  // namespace detail

std::vector<Eigen::Vector3d> grid_normals(const cloud::ViewCloud& c,
                                          std::vector<Eigen::Matrix3d>* covariances,
                                          double covariance_epsilon) {
  return detail::grid_normals_on(c,
                                 c.has_grid() ? detail::pixel_map(c) : std::vector<std::int32_t>(),
                                 covariances, covariance_epsilon);
}

std::vector<Eigen::Vector3d> grid_pca_normals(const cloud::ViewCloud& c, int radius_px,
                                              std::vector<Eigen::Matrix3d>* covariances,
                                              double covariance_epsilon) {
  return detail::grid_pca_normals_on(
      c, c.has_grid() ? detail::pixel_map(c) : std::vector<std::int32_t>(), radius_px, covariances,
      covariance_epsilon);
}

std::vector<Eigen::Vector3d> pca_normals(const std::vector<Eigen::Vector3f>& points, int k,
                                         std::vector<Eigen::Matrix3d>* covariances,
                                         double covariance_epsilon) {
  std::vector<Eigen::Vector3d> normals(points.size(), Eigen::Vector3d::Zero());
  if (covariances) covariances->assign(points.size(), Eigen::Matrix3d::Identity());
  if (points.empty()) return normals;
  const eval::NearestNeighbors tree(points);
  std::vector<std::size_t> all(points.size());
  std::iota(all.begin(), all.end(), std::size_t{0});
  detail::normals_of(tree, points, all, k, covariance_epsilon, normals, covariances);
  return normals;
}

}  // namespace tb::reg::core
