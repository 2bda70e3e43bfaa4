#include <gtest/gtest.h>

#include <cmath>

#include "eval/summary.hpp"

namespace tb::eval {
namespace {

TEST(Summary, SampleStandardDeviationOfAKnownList) {
  // Population std of {2,4,4,4,5,5,7,9} is 2; the sample std divides by n-1: sqrt(32/7).
  const std::vector<double> v = {2, 4, 4, 4, 5, 5, 7, 9};
  EXPECT_DOUBLE_EQ(sample_std(v), std::sqrt(32.0 / 7.0));
  const Summary s = summarize(v);
  EXPECT_EQ(s.count, 8u);
  EXPECT_DOUBLE_EQ(s.mean, 5.0);
  EXPECT_DOUBLE_EQ(s.median, 4.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(32.0 / 7.0));
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(232.0 / 8.0));
  EXPECT_DOUBLE_EQ(s.min, 2.0);
  EXPECT_DOUBLE_EQ(s.max, 9.0);
}

TEST(Summary, PercentilesInterpolateLinearlyBetweenRanks) {
  const std::vector<double> v = {5, 1, 4, 2, 3};  // unsorted on purpose
  const Summary s = summarize(v);
  // Sorted 1..5, position q/100·(n-1): p90 -> 3.6 -> 4.6; p95 -> 3.8 -> 4.8; p99 -> 3.96 -> 4.96.
  EXPECT_DOUBLE_EQ(s.p90, 4.6);
  EXPECT_DOUBLE_EQ(s.p95, 4.8);
  EXPECT_NEAR(s.p99, 4.96, 1e-12);
  EXPECT_DOUBLE_EQ(percentile_sorted({1, 2, 3, 4, 5}, 0), 1.0);
  EXPECT_DOUBLE_EQ(percentile_sorted({1, 2, 3, 4, 5}, 100), 5.0);
  EXPECT_THROW(percentile_sorted({}, 50), std::invalid_argument);
}

TEST(Summary, EmptyAndSingleValues) {
  EXPECT_EQ(summarize({}).count, 0u);
  const Summary one = summarize({3.5});
  EXPECT_DOUBLE_EQ(one.mean, 3.5);
  EXPECT_DOUBLE_EQ(one.std, 0.0);  // undefined for n = 1; reported as 0
  EXPECT_DOUBLE_EQ(one.p99, 3.5);
}

TEST(Summary, TableRowsAreAverageMedianAndSampleStd) {
  const TableSummary t = table_summary({0.89, 0.91, 0.85, 0.95});
  EXPECT_DOUBLE_EQ(t.average, 0.9);
  EXPECT_DOUBLE_EQ(t.median, 0.9);
  EXPECT_NEAR(t.std, std::sqrt((0.0001 + 0.0001 + 0.0025 + 0.0025) / 3.0), 1e-15);
  EXPECT_EQ(t.count, 4u);
}

}  // namespace
}  // namespace tb::eval
