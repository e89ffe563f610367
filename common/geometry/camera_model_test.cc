#include "geometry/camera_model.h"

#include <gtest/gtest.h>

namespace orchard::geometry {
namespace {

CameraModel RigCamera() {
  CameraModel c;
  c.width = 2448;
  c.height = 2048;
  c.fx = 1421.75;
  c.fy = 1421.15;
  c.cx = 1251.88;
  c.cy = 1037.39;
  c.k1 = -0.0233;
  c.k2 = 0.0227;
  c.p1 = -0.0011;
  c.p2 = -0.0021;
  return c;
}

TEST(CameraModelTest, ProjectUnprojectRoundTrip) {
  const CameraModel camera = RigCamera();
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(0, 0), Eigen::Vector2d(1200, 1000),
                                       Eigen::Vector2d(2447, 2047), Eigen::Vector2d(100, 1900)}) {
    const Eigen::Vector3d ray = Unproject(camera, pixel);
    EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
    const auto back = Project(camera, 3.0 * ray);
    ASSERT_TRUE(back.has_value());
    EXPECT_NEAR((*back - pixel).norm(), 0.0, 1e-6);
  }
}

TEST(CameraModelTest, BehindCameraDoesNotProject) {
  EXPECT_FALSE(Project(RigCamera(), Eigen::Vector3d(0, 0, -1)).has_value());
}

TEST(CameraModelTest, ScaledKeepsRays) {
  const CameraModel camera = RigCamera();
  const CameraModel half = ScaledCamera(camera, 0.5);
  EXPECT_EQ(half.width, 1224);
  EXPECT_EQ(half.height, 1024);
  const Eigen::Vector3d point(0.3, -0.2, 2.0);
  const Eigen::Vector2d full_px = *Project(camera, point);
  const Eigen::Vector2d half_px = *Project(half, point);
  EXPECT_NEAR((full_px.x() + 0.5) * 0.5 - 0.5, half_px.x(), 1e-9);
  EXPECT_NEAR((full_px.y() + 0.5) * 0.5 - 0.5, half_px.y(), 1e-9);
}

TEST(CameraModelTest, ValidateRejectsBadCamera) {
  CameraModel camera = RigCamera();
  EXPECT_TRUE(camera.Validate().ok());
  camera.fx = 0.0;
  EXPECT_FALSE(camera.Validate().ok());
}

}  // namespace
}  // namespace orchard::geometry
