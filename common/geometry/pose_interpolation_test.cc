#include "geometry/pose_interpolation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace orchard::geometry {
namespace {

TEST(PoseInterpolationTest, HalfwayIsHalfTheRotationAndTranslation) {
  const Pose a = MakePoseXyzRpy({0, 0, 0}, 0, 0, 0);
  const Pose b = MakePoseXyzRpy({2, 4, 0}, 0, 0, M_PI / 2);
  const Pose mid = InterpolatePose(a, b, 0.5);
  EXPECT_NEAR((mid.translation() - Eigen::Vector3d(1, 2, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(YawOf(mid), M_PI / 4, 1e-12);
}

TEST(PoseInterpolationTest, InterpolatesAtTimeAndClamps) {
  const std::vector<StampedPose> poses = {{0.0, MakePoseXyzRpy({0, 0, 0}, 0, 0, 0)},
                                          {1.0, MakePoseXyzRpy({1, 0, 0}, 0, 0, 0.2)},
                                          {3.0, MakePoseXyzRpy({1, 2, 0}, 0, 0, 0.4)}};
  EXPECT_NEAR(InterpolatePoseAt(poses, 2.0).translation().y(), 1.0, 1e-12);
  EXPECT_NEAR(YawOf(InterpolatePoseAt(poses, 2.0)), 0.3, 1e-12);
  EXPECT_NEAR(InterpolatePoseAt(poses, -5.0).translation().x(), 0.0, 1e-12);
  EXPECT_NEAR(InterpolatePoseAt(poses, 9.0).translation().y(), 2.0, 1e-12);
}

TEST(PoseTest, GravityAlignedKeepsYawOnly) {
  const Pose p = MakePoseXyzRpy({1, 2, 3}, 0.1, -0.2, 0.7);
  const Pose g = GravityAligned(p);
  EXPECT_NEAR(YawOf(g), YawOf(p), 1e-12);
  EXPECT_NEAR(g.linear().col(2).z(), 1.0, 1e-12);
}

TEST(PoseTest, WrapAngleStaysInHalfOpenPiRange) {
  EXPECT_NEAR(WrapAngle(0.3), 0.3, 1e-12);
  EXPECT_NEAR(WrapAngle(2 * M_PI + 0.3), 0.3, 1e-12);
  EXPECT_NEAR(WrapAngle(-2 * M_PI - 0.3), -0.3, 1e-12);
  EXPECT_NEAR(WrapAngle(M_PI + 0.1), -M_PI + 0.1, 1e-12);
  EXPECT_NEAR(std::abs(WrapAngle(3 * M_PI)), M_PI, 1e-9);
}

}  // namespace
}  // namespace orchard::geometry
