#include "fusion/voxel_map.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace orchard::fusion {
namespace {

TEST(VoxelMapTest, CountsAndCentroidsPerVoxel) {
  VoxelMap map;
  // Voxel [0, 0.05)^3 gets 3 points, the one at x in [-0.05, 0) gets 1, the one far away 2.
  map.Add(std::vector<Eigen::Vector3f>{{0.01f, 0.01f, 0.01f},
                                       {0.02f, 0.03f, 0.04f},
                                       {0.03f, 0.02f, 0.01f},
                                       {-0.01f, 0.01f, 0.01f},
                                       {120.01f, -35.02f, 2.01f},
                                       {120.03f, -35.04f, 2.03f}});
  EXPECT_EQ(map.size(), 3u);
  EXPECT_EQ(map.num_points(), 6);
  const std::vector<Eigen::Vector3f> points = map.Points();
  const std::vector<int> counts = map.Counts();
  ASSERT_EQ(points.size(), 3u);
  int found = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    if (counts[i] == 3) {
      EXPECT_TRUE(points[i].isApprox(Eigen::Vector3f(0.02f, 0.02f, 0.02f), 1e-5f));
      ++found;
    } else if (counts[i] == 1) {
      EXPECT_TRUE(points[i].isApprox(Eigen::Vector3f(-0.01f, 0.01f, 0.01f), 1e-5f));
      ++found;
    } else if (counts[i] == 2) {
      EXPECT_LT((points[i] - Eigen::Vector3f(120.02f, -35.03f, 2.02f)).norm(), 1e-4f);
      ++found;
    }
  }
  EXPECT_EQ(found, 3);
}

TEST(VoxelMapTest, RepeatedScansOfOneSceneDoNotGrowTheMap) {
  VoxelMapOptions options;
  options.voxel_size_m = 0.1;
  ASSERT_TRUE(options.Validate().ok());
  VoxelMap map(options);
  PointCloud cloud;
  for (int i = 0; i < 20; ++i) {
    for (int j = 0; j < 20; ++j) {
      cloud.x.push_back(0.1f * i + 0.05f);
      cloud.y.push_back(0.1f * j + 0.05f);
      cloud.z.push_back(1.05f);
      cloud.t.push_back(0.0f);
    }
  }
  for (int scan = 0; scan < 50; ++scan) map.Add(cloud.view());
  EXPECT_EQ(map.size(), 400u);
  const std::vector<int> counts = map.Counts();
  EXPECT_TRUE(std::all_of(counts.begin(), counts.end(), [](int c) { return c == 50; }));
  VoxelMapOptions bad;
  bad.voxel_size_m = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace orchard::fusion
