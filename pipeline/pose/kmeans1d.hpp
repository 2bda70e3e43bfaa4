#pragma once

// K-means clustering of scalar values given as a histogram (thesis §4.2.1 quantises the
// foreground depth of every frame into classes; in one dimension Lloyd's iterations on the
// histogram give the same clusters as on the pixels, at the cost of the histogram's length).

#include <cstddef>
#include <vector>

namespace tb::pose {

struct KMeans1D {
  std::vector<double> centers;     // ascending
  std::vector<double> boundaries;  // centers.size() - 1 midpoints: value v is in class i when
                                   // boundaries[i-1] < v <= boundaries[i]
  int iterations = 0;
};

// The first index i at which the running sum of histogram[0..i] reaches q * total (q in [0, 1];
// `total` the histogram's sum): the q-quantile's bin. histogram.size() when it never does.
std::size_t histogram_quantile(const std::vector<double>& histogram, double q, double total);

// Clusters the values `origin + i` weighted by histogram[i] into k classes. Deterministic: the
// centers start at the (j + 0.5)/k quantiles; iterations stop when no bin changes class (or
// after max_iterations). Fewer distinct values than k give fewer classes.
KMeans1D kmeans_histogram(const std::vector<double>& histogram, double origin, int k,
                          int max_iterations = 100);

}  // namespace tb::pose
