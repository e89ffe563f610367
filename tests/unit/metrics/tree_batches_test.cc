#include "metrics/tree_batches.h"

#include <gtest/gtest.h>

namespace orchard::metrics {
namespace {

using Batches = std::vector<std::vector<std::string>>;

TEST(TreeBatchesTest, NaturalOrder) {
  EXPECT_TRUE(NaturalLess("T2", "T10"));
  EXPECT_FALSE(NaturalLess("T10", "T2"));
  EXPECT_TRUE(NaturalLess("T09", "T10"));
  EXPECT_TRUE(NaturalLess("R1-T9", "R2-T1"));
  EXPECT_TRUE(NaturalLess("T1", "T01"));  // equal numbers: fewer zeros first
  EXPECT_FALSE(NaturalLess("T3", "T3"));
  EXPECT_TRUE(NaturalLess("T", "T1"));
  EXPECT_TRUE(NaturalLess("A", "B"));
}

TEST(TreeBatchesTest, ConsecutiveGroupsWithARemainder) {
  EXPECT_EQ(MakeTreeBatches({"T10", "T2", "T1", "T3", "T2"}, 3),
            (Batches{{"T1", "T2", "T3"}, {"T10"}}));
  EXPECT_EQ(MakeTreeBatches({"T1", "T2", "T3", "T4"}, 2), (Batches{{"T1", "T2"}, {"T3", "T4"}}));
  EXPECT_EQ(MakeTreeBatches({"T1", "T2"}, 1), (Batches{{"T1"}, {"T2"}}));
  EXPECT_TRUE(MakeTreeBatches({}, 3).empty());
  EXPECT_TRUE(MakeTreeBatches({"T1"}, 0).empty());
}

}  // namespace
}  // namespace orchard::metrics
