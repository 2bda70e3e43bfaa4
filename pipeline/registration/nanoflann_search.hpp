#pragma once

// A pcl::search::KdTree whose queries run on eval::NearestNeighbors (nanoflann) instead of
// FLANN. Debian's FLANN 1.9.2 opens an OpenMP parallel region on every single-point query, and
// ICP makes one query per source point per iteration: most of a registration's CPU went to
// thread-team start-up and futex calls, and it slowed several-fold on a loaded host (issue 17).
// Both trees are exact, so the neighbours are the same up to ties. Include only from a method's
// .cpp (PCL headers compile slowly).
//
// With a correspondence limit, a single-neighbour query (ICP's pair search, both ways, and
// GICP's) searches only within it, as the core does: PCL drops a pair farther than the limit,
// and a query with no point within it, which the unbounded search answered after visiting much
// of the tree, gets a point at an infinite distance, which PCL drops the same way.

#include <pcl/search/kdtree.h>

#include <cmath>
#include <memory>
#include <vector>

#include "eval/nearest.hpp"

namespace tb::reg::detail {

template <class P>
class NanoflannSearch : public pcl::search::KdTree<P> {
 public:
  using Base = pcl::search::KdTree<P>;
  using PointCloudConstPtr = typename Base::PointCloudConstPtr;
  using Ptr = std::shared_ptr<NanoflannSearch<P>>;

  // `pair_limit_mm`: the registration's correspondence limit (none: every query unbounded).
  explicit NanoflannSearch(double pair_limit_mm = INFINITY)
      : pair_bound_(
            std::isfinite(pair_limit_mm)
                ? std::nextafter(static_cast<float>(pair_limit_mm * pair_limit_mm), INFINITY)
                : INFINITY) {}

  void setInputCloud(const PointCloudConstPtr& cloud,
                     const pcl::IndicesConstPtr& indices = pcl::IndicesConstPtr()) override {
    this->input_ = cloud;
    this->indices_ = indices;
    ids_.clear();
    std::vector<Eigen::Vector3f> points;
    auto add = [&](pcl::index_t i) {
      const P& q = (*cloud)[static_cast<std::size_t>(i)];
      if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return;
      points.emplace_back(q.x, q.y, q.z);
      ids_.push_back(i);
    };
    if (indices && !indices->empty()) {
      for (const pcl::index_t i : *indices) add(i);
    } else {
      for (std::size_t i = 0; cloud && i < cloud->size(); ++i) add(static_cast<pcl::index_t>(i));
    }
    tree_ = points.empty() ? nullptr : std::make_shared<eval::NearestNeighbors>(points);
  }

  int nearestKSearch(const P& point, int k, pcl::Indices& k_indices,
                     std::vector<float>& k_sqr_distances) const override {
    k_indices.clear();
    k_sqr_distances.clear();
    if (!tree_ || k <= 0) return 0;
    if (k == 1 && std::isfinite(pair_bound_)) {
      float d2 = 0.0f;
      const std::size_t j =
          tree_->nearest_within(Eigen::Vector3f(point.x, point.y, point.z), pair_bound_, d2);
      k_indices.push_back(ids_[j == eval::NearestNeighbors::npos ? 0 : j]);
      k_sqr_distances.push_back(j == eval::NearestNeighbors::npos ? INFINITY : d2);
      return 1;
    }
    thread_local std::vector<std::size_t> found;
    const std::size_t want = std::min<std::size_t>(static_cast<std::size_t>(k), ids_.size());
    found.resize(want);
    k_sqr_distances.resize(want);
    const std::size_t n = tree_->knn(Eigen::Vector3f(point.x, point.y, point.z), want, found.data(),
                                     k_sqr_distances.data());
    k_sqr_distances.resize(n);
    k_indices.resize(n);
    for (std::size_t j = 0; j < n; ++j) k_indices[j] = ids_[found[j]];
    return static_cast<int>(n);
  }

  int radiusSearch(const P& point, double radius, pcl::Indices& k_indices,
                   std::vector<float>& k_sqr_distances, unsigned int max_nn = 0) const override {
    k_indices.clear();
    k_sqr_distances.clear();
    if (!tree_) return 0;
    const auto hits =
        tree_->within(Eigen::Vector3f(point.x, point.y, point.z), static_cast<float>(radius));
    const std::size_t n = max_nn > 0 ? std::min<std::size_t>(max_nn, hits.size()) : hits.size();
    for (std::size_t j = 0; j < n; ++j) {
      k_indices.push_back(ids_[hits[j].first]);
      k_sqr_distances.push_back(hits[j].second);
    }
    return static_cast<int>(n);
  }

 private:
  float pair_bound_;  // squared, a hair above the limit (a pair at the limit is kept)
  std::shared_ptr<eval::NearestNeighbors> tree_;
  pcl::Indices ids_;  // tree point -> cloud index
};

}  // namespace tb::reg::detail
