#include "pipeline/pose/kmeans1d.hpp"

#include <algorithm>
#include <stdexcept>

namespace tb::pose {

std::size_t histogram_quantile(const std::vector<double>& h, double q, double total) {
  double acc = 0.0;
  for (std::size_t i = 0; i < h.size(); ++i) {
    acc += h[i];
    if (acc >= q * total) return i;
  }
  return h.size();
}

KMeans1D kmeans_histogram(const std::vector<double>& h, double origin, int k, int max_iterations) {
  if (k < 1) throw std::invalid_argument("k-means needs at least one class");
  KMeans1D out;
  double total = 0.0;
  int distinct = 0;
  for (const double w : h) {
    total += w;
    distinct += w > 0.0;
  }
  if (total <= 0.0) return out;
  k = std::min(k, distinct);
  // Quantile start.
  std::vector<double> c(static_cast<std::size_t>(k));
  for (int j = 0; j < k; ++j)
    c[static_cast<std::size_t>(j)] =
        origin + static_cast<double>(histogram_quantile(h, (j + 0.5) / k, total));
  // Equal starting centers (a spike in the histogram) are spread to distinct occupied values.
  for (std::size_t j = 1; j < c.size(); ++j) c[j] = std::max(c[j], c[j - 1] + 1.0);
  std::vector<double> b(static_cast<std::size_t>(k > 0 ? k - 1 : 0));
  std::vector<double> prev_b;
  for (int it = 0; it < max_iterations; ++it) {
    for (std::size_t j = 0; j < b.size(); ++j) b[j] = 0.5 * (c[j] + c[j + 1]);
    out.iterations = it + 1;
    if (b == prev_b) break;
    prev_b = b;
    std::vector<double> w(c.size(), 0.0), s(c.size(), 0.0);
    std::size_t j = 0;
    for (std::size_t i = 0; i < h.size(); ++i) {
      const double v = origin + static_cast<double>(i);
      while (j < b.size() && v > b[j]) ++j;
      w[j] += h[i];
      s[j] += h[i] * v;
    }
    for (std::size_t q = 0; q < c.size(); ++q) {
      if (w[q] > 0.0) c[q] = s[q] / w[q];
    }
    std::sort(c.begin(), c.end());
  }
  out.centers = c;
  out.boundaries = b;
  return out;
}

}  // namespace tb::pose
