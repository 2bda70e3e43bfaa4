#pragma once

// Statistical outlier removal (thesis §4.4.3, Algorithm 2) through PCL's StatisticalOutlierRemoval.
//
// The thesis keeps a point when the mean distance to its k nearest neighbours, divided by the
// cloud's standard deviation, is below 0.05. We read that standard deviation as the cloud's
// spread about its centroid, s = sqrt(mean |p - centroid|^2) (a point's normalised distance is
// then dimensionless, and 0.05 s is about 10 mm on a torso view, several times the mean
// neighbour distance of a Kinect cloud at 0.8 m: a threshold that only isolated points exceed;
// read as the deviation of the neighbour distances instead, it would remove nearly every point).
// PCL keeps a point when its mean neighbour distance d <= mu + alpha sigma, with mu and sigma the
// mean and standard deviation of d over the cloud. The thesis's rule d < 0.05 s is therefore PCL
// with alpha = (0.05 s - mu) / sigma, computed for each cloud: that is what this function passes
// to PCL (mode Thesis; mu and sigma estimated on a regular subsample of at most ~12,000 points,
// which moves the effective threshold by about 1 % of sigma). Mode Pcl takes alpha directly.

#include <vector>

#include "pipeline/cloud/point_cloud.hpp"

namespace tb::cloud {

struct OutlierParams {
  enum class Mode { Thesis, Pcl };
  int k = 100;  // thesis: 100 for whole views, 25 for segments
  Mode mode = Mode::Thesis;
  double normalized_threshold = 0.05;  // Thesis mode
  double stddev_multiplier = 1.0;      // Pcl mode

  void validate() const;
};

struct OutlierStats {
  double mean_knn_mm = 0.0, std_knn_mm = 0.0;  // mu, sigma of the mean neighbour distances
  double spread_mm = 0.0;                      // s
  double alpha = 0.0;                          // the multiplier given to PCL
  std::size_t removed = 0;
};

// keep[i] for each point (fewer than k + 1 points: all kept).
std::vector<bool> statistical_outliers_keep(const ViewCloud& cloud, const OutlierParams& params,
                                            OutlierStats* stats = nullptr);

}  // namespace tb::cloud
