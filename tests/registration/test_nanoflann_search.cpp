// The k-d tree the PCL methods search with (the one test file of the suite that includes PCL).
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/registration/nanoflann_search.hpp"

namespace tb::reg {
namespace {

// The search the PCL methods get: a single-neighbour query looks only within the registration's
// correspondence limit, and a query with nothing there gets a point at an infinite distance,
// which PCL drops as it drops any pair beyond the limit; k > 1 (normals, covariances) and a
// search without a limit are unbounded.
TEST(NanoflannSearch, APairQueryLooksOnlyWithinTheLimit) {
  auto cloud = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (int i = 0; i < 50; ++i) cloud->push_back(pcl::PointXYZ(static_cast<float>(i), 0.0f, 0.0f));
  detail::NanoflannSearch<pcl::PointXYZ> bounded(20.0), unbounded;
  bounded.setInputCloud(cloud);
  unbounded.setInputCloud(cloud);
  pcl::Indices a, b;
  std::vector<float> da, db;
  // Within the limit, and at it exactly: the same point as the unbounded search.
  for (const pcl::PointXYZ& q :
       {pcl::PointXYZ(10.2f, 3.0f, 0.0f), pcl::PointXYZ(10.0f, 20.0f, 0.0f)}) {
    ASSERT_EQ(bounded.nearestKSearch(q, 1, a, da), 1);
    ASSERT_EQ(unbounded.nearestKSearch(q, 1, b, db), 1);
    EXPECT_EQ(a, b);
    EXPECT_EQ(da, db);
  }
  EXPECT_EQ(da[0], 400.0f);
  // Beyond it: one answer, infinitely far; the unbounded search gives the true 20.501 mm.
  const pcl::PointXYZ far(10.2f, 20.5f, 0.0f);
  ASSERT_EQ(bounded.nearestKSearch(far, 1, a, da), 1);
  EXPECT_TRUE(std::isinf(da[0]));
  ASSERT_EQ(unbounded.nearestKSearch(far, 1, b, db), 1);
  EXPECT_NEAR(db[0], 420.29f, 1e-3f);
  // k > 1 is never bounded.
  EXPECT_EQ(bounded.nearestKSearch(far, 3, a, da), 3);
  EXPECT_EQ(a, (pcl::Indices{10, 11, 9}));
  // The thesis profile's "no limit" (1e100 mm) is no bound either.
  detail::NanoflannSearch<pcl::PointXYZ> none(1e100);
  none.setInputCloud(cloud);
  ASSERT_EQ(none.nearestKSearch(far, 1, a, da), 1);
  EXPECT_NEAR(da[0], 420.29f, 1e-3f);
}

}  // namespace
}  // namespace tb::reg
