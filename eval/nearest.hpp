#pragma once

#include <Eigen/Core>
#include <memory>
#include <utility>
#include <vector>

namespace tb::eval {

// Exact nearest-neighbour queries in 3D over a fixed point set (a k-d tree; nanoflann behind a
// plain interface). Queries are thread-safe once built.
class NearestNeighbors {
 public:
  explicit NearestNeighbors(const std::vector<Eigen::Vector3f>& points);
  ~NearestNeighbors();
  NearestNeighbors(NearestNeighbors&&) noexcept;
  NearestNeighbors& operator=(NearestNeighbors&&) noexcept;

  // Index of the nearest point and its squared distance (mm²). The set must not be empty.
  std::size_t nearest(const Eigen::Vector3f& query, float& squared_distance) const;
  // The nearest point closer than sqrt(max_squared_distance), found by a search that prunes
  // every branch beyond it (the pairing of an ICP with a correspondence limit); the index and
  // squared distance of the same point `nearest` finds when that one is closer, else npos.
  static constexpr std::size_t npos = static_cast<std::size_t>(-1);
  std::size_t nearest_within(const Eigen::Vector3f& query, float max_squared_distance,
                             float& squared_distance) const;
  // Indices of the k nearest points (fewer when the set is smaller), nearest first.
  std::vector<std::size_t> knn(const Eigen::Vector3f& query, std::size_t k) const;
  // The same into caller buffers of k entries, with the squared distances; returns how many.
  std::size_t knn(const Eigen::Vector3f& query, std::size_t k, std::size_t* indices,
                  float* squared_distances) const;
  // Every point within `radius` (mm), nearest first, as (index, squared distance).
  std::vector<std::pair<std::size_t, float>> within(const Eigen::Vector3f& query,
                                                    float radius) const;
  std::size_t size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace tb::eval
