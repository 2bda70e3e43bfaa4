#include "pipeline/cloud/outlier_removal.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "eval/nearest.hpp"

namespace tb::cloud {

void OutlierParams::validate() const {
  if (k < 1 || k > 10000) throw std::invalid_argument("outlier_removal.k must be in [1, 10000]");
  if (!(normalized_threshold > 0.0))
    throw std::invalid_argument("outlier_removal.normalized_threshold must be > 0");
  if (!std::isfinite(stddev_multiplier))
    throw std::invalid_argument("outlier_removal.stddev_multiplier must be finite");
}

std::vector<bool> statistical_outliers_keep(const ViewCloud& cloud, const OutlierParams& p,
                                            OutlierStats* stats) {
  p.validate();
  const std::size_t n = cloud.size();
  std::vector<bool> keep(n, true);
  if (n <= static_cast<std::size_t>(p.k)) return keep;
  OutlierStats st;
  double alpha = p.stddev_multiplier;
  const eval::NearestNeighbors tree(cloud.points);
  const bool thesis = p.mode == OutlierParams::Mode::Thesis;
  // Thesis mode: mu and sigma of the mean distances to the k nearest neighbours (the point itself
  // excluded, as PCL does) are estimated on every `stride`-th point (at most ~12,000 of them),
  // each against the whole cloud: the mapped threshold is then within about 1 % of mu + sigma of
  // 0.05 s. Those points' neighbours are the ones the filter's own pass below finds, so their
  // distances are summed there, in double, from the same query.
  const std::size_t stride = std::max<std::size_t>(1, n / 12000);
  std::vector<double> sampled(thesis ? (n + stride - 1) / stride : 0);
  const auto sample_mean = [&](const Eigen::Vector3f& q, const std::size_t* idx, std::size_t got) {
    double s = 0.0;
    for (std::size_t m = 1; m < got; ++m) s += (cloud.points[idx[m]] - q).norm();
    return s / static_cast<double>(got - 1);
  };
  // PCL's StatisticalOutlierRemoval (1.13, applyFilterIndices), step for step and with its
  // float/double mix, on the nanoflann tree: Debian's FLANN, behind PCL's tree, opens an OpenMP
  // region on every query (issue 17). Each point's mean distance to its k nearest others (the
  // first of the k + 1 found is the point itself); a point farther on average than mean + alpha
  // * stddev of those means is an outlier.
  const std::size_t k1 = static_cast<std::size_t>(p.k) + 1;
  std::vector<float> mean_d(n, 0.0f);
  std::vector<char> valid(n, 0);
#pragma omp parallel
  {
    std::vector<std::size_t> idx(k1);
    std::vector<float> d2(k1);
#pragma omp for schedule(dynamic, 256)
    for (long j = 0; j < static_cast<long>(n); ++j) {
      const auto i = static_cast<std::size_t>(j);
      const Eigen::Vector3f& q = cloud.points[i];
      const bool sample = thesis && i % stride == 0;
      const bool finite = q.allFinite();
      if (!finite && !sample) continue;  // PCL skips it; the thesis sample keeps every stride-th
      const std::size_t got = tree.knn(q, k1, idx.data(), d2.data());
      if (sample) sampled[i / stride] = sample_mean(q, idx.data(), got);
      if (!finite || got == 0) continue;
      double sum = 0.0;
      for (std::size_t m = 1; m < k1; ++m) sum += std::sqrt(d2[m]);
      mean_d[i] = static_cast<float>(sum / p.k);
      valid[i] = 1;
    }
  }
  if (thesis) {
    double sum = 0.0, sum2 = 0.0;
    for (const double v : sampled) {
      sum += v;
      sum2 += v * v;
    }
    const auto m = static_cast<double>(sampled.size());
    st.mean_knn_mm = sum / m;
    st.std_knn_mm = m > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * st.mean_knn_mm) / (m - 1))) : 0.0;
    const Eigen::Vector3f c = cloud.centroid();
    double spread = 0.0;
    for (const auto& q : cloud.points) spread += (q - c).squaredNorm();
    st.spread_mm = std::sqrt(spread / static_cast<double>(n));
    alpha = st.std_knn_mm > 0.0
                ? (p.normalized_threshold * st.spread_mm - st.mean_knn_mm) / st.std_knn_mm
                : 1e9;
  }
  st.alpha = alpha;
  double sum = 0.0, sq_sum = 0.0;
  for (const float d : mean_d) {
    sum += d;
    sq_sum += d * d;
  }
  const auto n_valid = static_cast<double>(std::count(valid.begin(), valid.end(), 1));
  const double mean = sum / n_valid;
  const double variance = (sq_sum - sum * sum / n_valid) / (n_valid - 1.0);
  const double threshold = mean + alpha * std::sqrt(variance);
  st.removed = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (mean_d[i] > threshold) {
      keep[i] = false;
      ++st.removed;
    }
  }
  if (stats) *stats = st;
  return keep;
}

}  // namespace tb::cloud
