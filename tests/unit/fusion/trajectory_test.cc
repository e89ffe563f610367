#include "fusion/trajectory.h"

#include <gtest/gtest.h>

#include <vector>

#include "geometry/pose_interpolation.h"

namespace orchard::fusion {
namespace {

geometry::Pose PoseAt(double t) {
  return geometry::MakePoseXyzRpy(Eigen::Vector3d(t, 0.3 * t, 0.1), 0.05 * t, -0.02 * t, 0.4 * t);
}

TEST(TrajectoryTest, SortsInsertsAndInterpolatesLikeTheReference) {
  Trajectory trajectory;
  std::vector<geometry::StampedPose> reference;
  for (double t : {0.0, 0.1, 0.2, 0.3, 0.4}) reference.push_back({t, PoseAt(t)});
  for (double t : {0.2, 0.0, 0.4, 0.1, 0.3}) ASSERT_TRUE(trajectory.Add({t, PoseAt(t)}).ok());
  ASSERT_EQ(trajectory.size(), 5u);
  EXPECT_DOUBLE_EQ(trajectory.first_stamp_s(), 0.0);
  EXPECT_DOUBLE_EQ(trajectory.latest_stamp_s(), 0.4);
  for (double t = 0.0; t <= 0.4; t += 0.013) {
    const auto pose = trajectory.At(t);
    ASSERT_TRUE(pose.ok());
    EXPECT_TRUE(pose->isApprox(geometry::InterpolatePoseAt(reference, t), 1e-12)) << t;
  }
  EXPECT_TRUE(trajectory.Covers(0.0));
  EXPECT_TRUE(trajectory.Covers(0.4));
  EXPECT_FALSE(trajectory.Covers(0.41));
  EXPECT_EQ(trajectory.At(-0.01).status().code(), absl::StatusCode::kOutOfRange);
}

TEST(TrajectoryTest, SameStampReplaces) {
  Trajectory trajectory;
  ASSERT_TRUE(trajectory.Add({1.0, PoseAt(1.0)}).ok());
  ASSERT_TRUE(trajectory.Add({2.0, PoseAt(2.0)}).ok());
  ASSERT_TRUE(trajectory.Add({1.0, PoseAt(5.0)}).ok());
  EXPECT_EQ(trajectory.size(), 2u);
  EXPECT_TRUE(trajectory.At(1.0)->isApprox(PoseAt(5.0)));
}

TEST(TrajectoryTest, RejectsNonFinite) {
  Trajectory trajectory;
  geometry::Pose bad = geometry::Pose::Identity();
  bad.translation().x() = std::nan("");
  EXPECT_FALSE(trajectory.Add({0.0, bad}).ok());
  EXPECT_FALSE(trajectory.Add({std::nan(""), PoseAt(0.0)}).ok());
}

TEST(TrajectoryTest, DropBeforeKeepsWhatInterpolationNeeds) {
  Trajectory trajectory;
  for (int i = 0; i <= 10; ++i) ASSERT_TRUE(trajectory.Add({0.1 * i, PoseAt(0.1 * i)}).ok());
  const geometry::Pose before = *trajectory.At(0.55);
  trajectory.DropBefore(0.55);
  EXPECT_EQ(trajectory.size(), 6u);
  EXPECT_TRUE(trajectory.Covers(0.55));
  EXPECT_FALSE(trajectory.Covers(0.45));
  EXPECT_TRUE(trajectory.At(0.55)->isApprox(before, 1e-12));
}

}  // namespace
}  // namespace orchard::fusion
