#include "metrics/summary_stats.h"

#include <gtest/gtest.h>

#include <cmath>

namespace orchard::metrics {
namespace {

TEST(SummaryStatsTest, PopulationStatistics) {
  const SummaryStats s = Summarize({4, 1, 3, 2});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));
  EXPECT_DOUBLE_EQ(s.median, 2.5);
  EXPECT_DOUBLE_EQ(s.min, 1);
  EXPECT_DOUBLE_EQ(s.max, 4);
  EXPECT_DOUBLE_EQ(Summarize({5, 1, 9}).median, 5);
  EXPECT_EQ(Summarize({}).count, 0);
  EXPECT_DOUBLE_EQ(Summarize({7}).std, 0.0);
}

}  // namespace
}  // namespace orchard::metrics
