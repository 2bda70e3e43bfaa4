#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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

// median() selects the middle values instead of sorting: the same value as the sorted list's
// 50th percentile, for odd and even counts, unsorted input, ties and one value.
TEST(Summary, TheMedianIsTheSortedListsFiftiethPercentile) {
  for (std::vector<double> v : std::vector<std::vector<double>>{
           {7}, {3, 1}, {5, 1, 4}, {9, 2, 7, 4}, {2, 2, 1, 2, 3, 3}, {0.5, -1, 8, 8, 3, 2, 11}}) {
    const double m = median(v);
    std::sort(v.begin(), v.end());
    EXPECT_EQ(m, percentile_sorted(v, 50.0));
  }
  EXPECT_DOUBLE_EQ(median({9, 2, 7, 4}), 5.5);
  EXPECT_EQ(median({}), 0.0);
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

TEST(Summary, SelectedPercentilesEqualTheSortedListsWithTiesAndAnyLength) {
  // summarize finds its order statistics by selection: on lists with repeated values and of
  // every parity, each percentile, min and max must be exactly what the sorted list gives.
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> value(0, 40);  // few distinct values: many ties
  for (const std::size_t n : {1u, 2u, 3u, 10u, 11u, 100u, 1001u}) {
    std::vector<double> v(n);
    for (double& x : v) x = 0.25 * value(rng);
    const Summary s = summarize(v);
    std::sort(v.begin(), v.end());
    EXPECT_EQ(s.min, v.front());
    EXPECT_EQ(s.max, v.back());
    EXPECT_EQ(s.median, percentile_sorted(v, 50.0)) << n;
    EXPECT_EQ(s.p90, percentile_sorted(v, 90.0)) << n;
    EXPECT_EQ(s.p95, percentile_sorted(v, 95.0)) << n;
    EXPECT_EQ(s.p99, percentile_sorted(v, 99.0)) << n;
  }
}

TEST(Summary, EmptyAndSingleValues) {
  EXPECT_EQ(summarize({}).count, 0u);
  const Summary one = summarize({3.5});
  EXPECT_DOUBLE_EQ(one.mean, 3.5);
  EXPECT_DOUBLE_EQ(one.std, 0.0);  // undefined for n = 1; reported as 0
  EXPECT_DOUBLE_EQ(one.p99, 3.5);
}

TEST(Summary, TableRowsAreAverageMedianAndPopulationStdAsTheThesisPrints) {
  const TableSummary t = table_summary({0.89, 0.91, 0.85, 0.95});
  EXPECT_DOUBLE_EQ(t.average, 0.9);
  EXPECT_DOUBLE_EQ(t.median, 0.9);
  EXPECT_NEAR(t.std, std::sqrt((0.0001 + 0.0001 + 0.0025 + 0.0025) / 4.0), 1e-15);
  // Thesis table B.5, rPC_F column (23 patients): its printed deviation is 7.55.
  const std::vector<double> b5 = {24.38, 2.06,  10.34, 25.47, 20.70, 23.25, 19.15, 16.58,
                                  12.93, 13.54, 13.28, 7.40,  14.12, 22.15, 8.13,  32.04,
                                  6.40,  17.90, 8.60,  8.84,  6.93,  12.14, 25.74};
  EXPECT_NEAR(table_summary(b5).std, 7.55, 0.005);
  EXPECT_NEAR(table_summary(b5).median, 13.54, 1e-12);
  EXPECT_EQ(t.count, 4u);
}

}  // namespace
}  // namespace tb::eval
