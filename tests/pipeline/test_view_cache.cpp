// The cache through which a patient's scenarios share clouds (pipeline/model/reconstruct.hpp).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "pipeline/model/reconstruct.hpp"

namespace {

using tb::cloud::ViewCloud;
using tb::model::ViewCache;

ViewCloud cloud_of(float x) {
  ViewCloud c;
  c.points.emplace_back(x, 0.0f, 0.0f);
  return c;
}

TEST(ViewCache, MakesEachKeyOnceAndKeepsKeysApart) {
  ViewCache cache;
  int made = 0;
  auto make = [&](float x) {
    return [&made, x] {
      ++made;
      return cloud_of(x);
    };
  };
  EXPECT_EQ(cache.cloud("a", make(1.0f)).points[0].x(), 1.0f);
  EXPECT_EQ(cache.cloud("a", make(2.0f)).points[0].x(), 1.0f);  // the first result, not made again
  EXPECT_EQ(cache.cloud("b", make(3.0f)).points[0].x(), 3.0f);
  EXPECT_EQ(made, 2);
}

TEST(ViewCache, ConcurrentCallersOfOneKeyWaitForOneComputation) {
  ViewCache cache;
  std::atomic<int> made{0};
  auto slow = [&] {
    ++made;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    return cloud_of(7.0f);
  };
  std::vector<float> seen(4, 0.0f);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < seen.size(); ++i)
    threads.emplace_back([&, i] { seen[i] = cache.cloud("k", slow).points[0].x(); });
  for (auto& t : threads) t.join();
  EXPECT_EQ(made.load(), 1);
  for (const float x : seen) EXPECT_EQ(x, 7.0f);
}

TEST(ViewCache, AFailureReachesEveryCallerOfItsKey) {
  ViewCache cache;
  auto fail = []() -> ViewCloud { throw std::runtime_error("depth frame unreadable"); };
  EXPECT_THROW(cache.cloud("k", fail), std::runtime_error);
  try {
    cache.cloud("k", [] { return cloud_of(1.0f); });  // the cached failure, not a new attempt
    FAIL() << "expected the cached failure";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "depth frame unreadable");
  }
}

}  // namespace
