#include "eval/nearest.hpp"

#include <algorithm>
#include <nanoflann.hpp>
#include <stdexcept>

namespace tb::eval {

struct NearestNeighbors::Impl {
  struct Adaptor {
    const std::vector<Eigen::Vector3f>& pts;
    std::size_t kdtree_get_point_count() const { return pts.size(); }
    float kdtree_get_pt(std::size_t i, std::size_t dim) const {
      return pts[i][static_cast<int>(dim)];
    }
    template <class Box>
    bool kdtree_get_bbox(Box&) const {
      return false;
    }
  };
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<float, Adaptor>,
                                                   Adaptor, 3, std::size_t>;

  explicit Impl(const std::vector<Eigen::Vector3f>& p)
      : points(p),
        adaptor{points},
        tree(3, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {
    tree.buildIndex();
  }

  std::vector<Eigen::Vector3f> points;  // owned copy: the tree refers to it
  Adaptor adaptor;
  Tree tree;
};

NearestNeighbors::NearestNeighbors(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty())
    throw std::invalid_argument("nearest-neighbour search over an empty point set");
  impl_ = std::make_unique<Impl>(points);
}
NearestNeighbors::~NearestNeighbors() = default;
NearestNeighbors::NearestNeighbors(NearestNeighbors&&) noexcept = default;
NearestNeighbors& NearestNeighbors::operator=(NearestNeighbors&&) noexcept = default;

std::size_t NearestNeighbors::nearest(const Eigen::Vector3f& query, float& squared_distance) const {
  std::size_t index = 0;
  impl_->tree.knnSearch(query.data(), 1, &index, &squared_distance);
  return index;
}

namespace {

// nanoflann's result-set interface for one neighbour, starting from a bound instead of infinity:
// the search skips every leaf and branch farther than the best so far, as its own 1-NN set does,
// so the point found is the one knnSearch(k = 1) finds whenever that one is within the bound.
struct NearestWithinSet {
  float best;
  std::size_t index = NearestNeighbors::npos;
  float worstDist() const { return best; }
  bool full() const { return index != NearestNeighbors::npos; }
  bool addPoint(float d, std::size_t i) {
    if (d < best) {
      best = d;
      index = i;
    }
    return true;
  }
};

}  // namespace

std::size_t NearestNeighbors::nearest_within(const Eigen::Vector3f& query,
                                             float max_squared_distance,
                                             float& squared_distance) const {
  NearestWithinSet set{max_squared_distance};
  impl_->tree.findNeighbors(set, query.data(), nanoflann::SearchParams());
  squared_distance = set.best;
  return set.index;
}

std::vector<std::size_t> NearestNeighbors::knn(const Eigen::Vector3f& query, std::size_t k) const {
  k = std::min(k, impl_->points.size());
  std::vector<std::size_t> indices(k);
  std::vector<float> sq(k);
  const std::size_t found = impl_->tree.knnSearch(query.data(), k, indices.data(), sq.data());
  indices.resize(found);
  return indices;
}

std::size_t NearestNeighbors::knn(const Eigen::Vector3f& query, std::size_t k, std::size_t* indices,
                                  float* squared_distances) const {
  k = std::min(k, impl_->points.size());
  if (k == 0) return 0;
  return impl_->tree.knnSearch(query.data(), k, indices, squared_distances);
}

std::vector<std::pair<std::size_t, float>> NearestNeighbors::within(const Eigen::Vector3f& query,
                                                                    float radius) const {
  std::vector<std::pair<std::size_t, float>> out;
  nanoflann::SearchParams params;
  params.sorted = true;
  // The L2 adaptors compare squared distances.
  impl_->tree.radiusSearch(query.data(), radius * radius, out, params);
  return out;
}

std::size_t NearestNeighbors::size() const { return impl_->points.size(); }

}  // namespace tb::eval
