#include "fusion/projection.h"

#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "test_util.h"

namespace orchard::fusion {
namespace {

struct Reference {
  uint32_t index;
  Eigen::Vector2d pixel;
  double depth;
};

std::vector<Reference> ReferenceProjection(const geometry::CameraModel& camera,
                                           const geometry::Pose& camera_from_map,
                                           const PointCloud& cloud,
                                           const ProjectionOptions& options) {
  std::vector<Reference> out;
  for (size_t i = 0; i < cloud.size(); ++i) {
    const Eigen::Vector3d p = camera_from_map * Eigen::Vector3d(cloud.x[i], cloud.y[i], cloud.z[i]);
    if (p.z() > options.max_depth_m) continue;
    const auto pixel = geometry::Project(camera, p, options.min_depth_m);
    if (!pixel || !geometry::InImage(camera, *pixel)) continue;
    out.push_back({static_cast<uint32_t>(i), *pixel, p.z()});
  }
  return out;
}

TEST(ProjectionTest, MatchesGeometryProjectPerPoint) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  const geometry::Pose map_from_camera =
      geometry::MakePoseXyzRpy(Eigen::Vector3d(12.0, -3.0, 1.4), 0.3, -0.2, 1.1);
  const geometry::Pose camera_from_map = map_from_camera.inverse();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lateral(-1.3, 1.3);
  std::uniform_real_distribution<double> depth(-3.0, 10.0);
  PointCloud cloud;
  for (int i = 0; i < 200000; ++i) {
    const double z = depth(rng);
    const Eigen::Vector3d p_camera(lateral(rng) * std::abs(z), lateral(rng) * std::abs(z), z);
    const Eigen::Vector3f p = (map_from_camera * p_camera).cast<float>();
    cloud.x.push_back(p.x());
    cloud.y.push_back(p.y());
    cloud.z.push_back(p.z());
    cloud.t.push_back(0.0f);
  }
  ProjectionOptions options;
  const ProjectedPoints projected = ProjectPoints(camera, camera_from_map, cloud.view(), options);
  const std::vector<Reference> reference =
      ReferenceProjection(camera, camera_from_map, cloud, options);

  ASSERT_GT(reference.size(), 10000u);
  ASSERT_EQ(projected.size(), reference.size());
  double worst_px = 0.0;
  for (size_t i = 0; i < reference.size(); ++i) {
    ASSERT_EQ(projected.index[i], reference[i].index);
    worst_px = std::max({worst_px, std::abs(projected.u[i] - reference[i].pixel.x()),
                         std::abs(projected.v[i] - reference[i].pixel.y())});
    EXPECT_NEAR(projected.depth[i], reference[i].depth, 1e-5);
  }
  EXPECT_LT(worst_px, 1e-3);
}

TEST(ProjectionTest, ReusesBuffersAndHandlesEmptyAndTails) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  ProjectedPoints out;
  ProjectPoints(camera, geometry::Pose::Identity(), PointCloudView{}, ProjectionOptions{}, &out);
  EXPECT_TRUE(out.empty());
  PointCloud cloud;
  for (int i = 0; i < 1027; ++i) {  // not a multiple of the block size
    cloud.x.push_back(0.0f);
    cloud.y.push_back(0.0f);
    cloud.z.push_back(i % 2 == 0 ? 2.0f : -2.0f);
    cloud.t.push_back(0.0f);
  }
  ProjectPoints(camera, geometry::Pose::Identity(), cloud.view(), ProjectionOptions{}, &out);
  ASSERT_EQ(out.size(), 514u);
  EXPECT_EQ(out.index.back(), 1026u);
  EXPECT_NEAR(out.u[0], camera.cx, 1e-4);
  EXPECT_NEAR(out.v[0], camera.cy, 1e-4);
}

TEST(ProjectionTest, DepthLimits) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  PointCloud cloud;
  for (float z : {0.2f, 0.31f, 7.9f, 8.1f}) {
    cloud.x.push_back(0.0f);
    cloud.y.push_back(0.0f);
    cloud.z.push_back(z);
    cloud.t.push_back(0.0f);
  }
  const ProjectedPoints out =
      ProjectPoints(camera, geometry::Pose::Identity(), cloud.view(), ProjectionOptions{});
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out.index[0], 1u);
  EXPECT_EQ(out.index[1], 2u);
}

TEST(ProjectionTest, FrustumCullsPointsThatRadtanFoldsBackIntoTheImage) {
  geometry::CameraModel camera;
  camera.width = 300;
  camera.height = 300;
  camera.fx = camera.fy = 500.0;
  camera.cx = camera.cy = 149.5;
  camera.k1 = -0.5;  // r (1 - 0.5 r^2) turns back beyond r = 0.82
  PointCloud cloud;
  cloud.x = {1.5f, 0.1f};
  cloud.y = {0.0f, 0.0f};
  cloud.z = {1.0f, 1.0f};
  cloud.t = {0.0f, 0.0f};
  const auto folded = geometry::Project(camera, Eigen::Vector3d(1.5, 0.0, 1.0));
  ASSERT_TRUE(folded && geometry::InImage(camera, *folded));  // the model's artefact
  const ProjectedPoints out =
      ProjectPoints(camera, geometry::Pose::Identity(), cloud.view(), ProjectionOptions{});
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out.index[0], 1u);
}

TEST(ProjectionTest, ImageBoundsCoverTheImage) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  const NormalizedBounds b = ImageBounds(camera, 0.0);
  for (const Eigen::Vector2d& pixel : {Eigen::Vector2d(-0.5, -0.5), Eigen::Vector2d(639.4, 479.4),
                                       Eigen::Vector2d(0.0, 240.0), Eigen::Vector2d(320.0, 0.0)}) {
    const Eigen::Vector3d ray = geometry::Unproject(camera, pixel);
    EXPECT_GE(ray.x() / ray.z(), b.x_min - 1e-6);
    EXPECT_LE(ray.x() / ray.z(), b.x_max + 1e-6);
    EXPECT_GE(ray.y() / ray.z(), b.y_min - 1e-6);
    EXPECT_LE(ray.y() / ray.z(), b.y_max + 1e-6);
  }
  ProjectionOptions inverted;
  inverted.min_depth_m = 2.0;
  inverted.max_depth_m = 1.0;
  EXPECT_FALSE(inverted.Validate().ok());
}

}  // namespace
}  // namespace orchard::fusion
