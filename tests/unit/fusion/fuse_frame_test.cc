#include "fusion/fuse_frame.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "test_util.h"

namespace orchard::fusion {
namespace {

const Eigen::Vector3d kFruit(0.05, -0.02, 1.5);  // camera frame
constexpr double kRadius = 0.035;

bool RayHitsSphere(const Eigen::Vector3d& ray, const Eigen::Vector3d& centre, double radius,
                   double* distance) {
  const double b = ray.dot(centre);
  const double disc = b * b - centre.squaredNorm() + radius * radius;
  if (disc < 0.0) return false;
  *distance = b - std::sqrt(disc);
  return true;
}

// A leaf disc in front of the fruit's left part, in the camera frame.
const Eigen::Vector3d kLeaf(-0.005, -0.02, 1.35);
constexpr double kLeafRadius = 0.03;

bool RayHitsLeaf(const Eigen::Vector3d& ray) {
  const Eigen::Vector3d hit = ray * (kLeaf.z() / ray.z());
  return (hit - kLeaf).norm() < kLeafRadius;
}

struct Scene {
  geometry::CameraModel camera = testing::DistortedCamera();
  CameraView view;
  PointCloud cloud;                            // map frame
  std::vector<Eigen::Vector3d> visible_fruit;  // map frame, visible in the image
  segmentation::Instance instance;
};

void AddPoint(Scene* scene, const Eigen::Vector3d& p_camera) {
  const Eigen::Vector3f p = (scene->view.map_from_camera * p_camera).cast<float>();
  scene->cloud.x.push_back(p.x());
  scene->cloud.y.push_back(p.y());
  scene->cloud.z.push_back(p.z());
  scene->cloud.t.push_back(0.0f);
}

// The fruit's visible surface points, a leaf in front, a wall of leaves 0.2 m behind and two
// stray points in front inside the mask; the mask is the fruit's unoccluded pixels.
Scene MakeScene() {
  Scene scene;
  scene.view.frame = 12;
  scene.view.stamp_s = 100.0;
  scene.view.map_from_camera =
      geometry::MakePoseXyzRpy(Eigen::Vector3d(3.0, -1.0, 1.2), -1.6, 0.05, 1.4);

  cv::Mat full(scene.camera.height, scene.camera.width, CV_8UC1, cv::Scalar(0));
  for (int v = 0; v < scene.camera.height; ++v) {
    for (int u = 0; u < scene.camera.width; ++u) {
      const Eigen::Vector3d ray = geometry::Unproject(scene.camera, Eigen::Vector2d(u, v));
      double distance = 0.0;
      if (RayHitsSphere(ray, kFruit, kRadius, &distance) && !RayHitsLeaf(ray)) {
        full.at<uint8_t>(v, u) = 255;
      }
    }
  }
  scene.instance.box = cv::boundingRect(full);
  scene.instance.mask = full(scene.instance.box).clone();
  scene.instance.area_px = cv::countNonZero(scene.instance.mask);
  scene.instance.score = 0.8f;

  constexpr int kSamples = 4000;  // Fibonacci sphere
  for (int i = 0; i < kSamples; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / kSamples;
    const double phi = i * M_PI * (3.0 - std::sqrt(5.0));
    const Eigen::Vector3d n(std::sqrt(1 - z * z) * std::cos(phi),
                            std::sqrt(1 - z * z) * std::sin(phi), z);
    const Eigen::Vector3d p = kFruit + kRadius * n;
    if (n.dot(p) >= 0.0) continue;  // faces away from the camera
    AddPoint(&scene, p);
    const auto pixel = geometry::Project(scene.camera, p);
    const int u = static_cast<int>(std::floor(pixel->x() + 0.5));
    const int v = static_cast<int>(std::floor(pixel->y() + 0.5));
    if (full.at<uint8_t>(v, u) != 0) scene.visible_fruit.push_back(scene.view.map_from_camera * p);
  }
  for (double x = -0.06; x <= 0.06; x += 0.004) {
    for (double y = -0.06; y <= 0.06; y += 0.004) {
      if (std::hypot(x, y) * 0.6 < kLeafRadius - 0.003) {
        AddPoint(&scene, Eigen::Vector3d(kLeaf.x() + x * 0.6, kLeaf.y() + y * 0.6, kLeaf.z()));
      }
      AddPoint(&scene, Eigen::Vector3d(kFruit.x() + x * 1.2, kFruit.y() + y * 1.2, 1.7));
    }
  }
  for (double dy : {-0.004, 0.004}) {
    AddPoint(&scene, Eigen::Vector3d(kFruit.x() * 1.1 / 1.5, (kFruit.y() + dy) * 1.1 / 1.5, 1.1));
  }
  return scene;
}

Eigen::Vector3d Mean(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : points) sum += p;
  return sum / static_cast<double>(points.size());
}

TEST(FuseFrameTest, DepthGatingKeepsTheVisibleFruitSurface) {
  const Scene scene = MakeScene();
  ASSERT_GT(scene.visible_fruit.size(), 300u);
  const Eigen::Vector3d truth = Mean(scene.visible_fruit);

  const auto gated =
      FuseFrame(scene.camera, scene.view, scene.cloud.view(), {scene.instance}, FusionOptions{});
  ASSERT_TRUE(gated.ok()) << gated.status();
  ASSERT_EQ(gated->size(), 1u);
  const Observation& obs = gated->front();
  EXPECT_TRUE(obs.HasPoints());
  EXPECT_LT((obs.centroid_map - truth).norm(), 0.01);
  EXPECT_NEAR(obs.points_map.size(), scene.visible_fruit.size(), 0.05 * scene.visible_fruit.size());
  EXPECT_GT(obs.points_in_mask, static_cast<int>(obs.points_map.size()) + 50);
  EXPECT_NEAR(obs.depth_m, kFruit.z() - 0.5 * kRadius, 0.01);
  EXPECT_EQ(obs.frame, 12);
  EXPECT_DOUBLE_EQ(obs.stamp_s, 100.0);
  EXPECT_EQ(obs.box, scene.instance.box);
  EXPECT_EQ(obs.area_px, scene.instance.area_px);
  EXPECT_FLOAT_EQ(obs.score, 0.8f);

  FusionOptions off;
  off.depth_gating = false;
  const auto all = FuseFrame(scene.camera, scene.view, scene.cloud.view(), {scene.instance}, off);
  ASSERT_TRUE(all.ok());
  const Observation& raw = all->front();
  EXPECT_EQ(raw.points_in_mask, obs.points_in_mask);
  EXPECT_EQ(static_cast<int>(raw.points_map.size()), raw.points_in_mask);
  EXPECT_GT((raw.centroid_map - truth).norm(), 0.02);
  EXPECT_GT((raw.centroid_map - truth).norm(), 5.0 * (obs.centroid_map - truth).norm());
}

TEST(FuseFrameTest, OcclusionTestDropsPointsBehindTheNearestSurface) {
  const Scene scene = MakeScene();
  const Eigen::Vector3d truth = Mean(scene.visible_fruit);
  FusionOptions options;
  options.depth_gating = false;
  options.occlusion_test = true;
  const auto fused =
      FuseFrame(scene.camera, scene.view, scene.cloud.view(), {scene.instance}, options);
  ASSERT_TRUE(fused.ok());
  // The two stray points in front shadow their cells only; the wall behind is gone.
  EXPECT_LT((fused->front().centroid_map - truth).norm(), 0.02);
  options.depth_gating = true;
  const auto both =
      FuseFrame(scene.camera, scene.view, scene.cloud.view(), {scene.instance}, options);
  ASSERT_TRUE(both.ok());
  EXPECT_LT((both->front().centroid_map - truth).norm(), 0.01);
}

TEST(FuseFrameTest, InstanceWithoutPointsIsKeptAndOverlapsShare) {
  const Scene scene = MakeScene();
  segmentation::Instance empty;
  empty.box = cv::Rect(10, 10, 6, 4);
  empty.mask = cv::Mat(4, 6, CV_8UC1, cv::Scalar(0));
  empty.mask.at<uint8_t>(1, 2) = 255;
  empty.area_px = 1;
  const auto fused = FuseFrame(scene.camera, scene.view, scene.cloud.view(),
                               {scene.instance, empty, scene.instance}, FusionOptions{});
  ASSERT_TRUE(fused.ok());
  ASSERT_EQ(fused->size(), 3u);
  const Observation& none = (*fused)[1];
  EXPECT_FALSE(none.HasPoints());
  EXPECT_EQ(none.points_in_mask, 0);
  EXPECT_EQ(none.depth_m, 0.0);
  EXPECT_EQ(none.instance, 1);
  EXPECT_EQ(none.pixel_centroid, Eigen::Vector2d(12.0, 11.0));
  EXPECT_EQ((*fused)[0].points_map.size(), (*fused)[2].points_map.size());
  EXPECT_EQ((*fused)[0].centroid_map, (*fused)[2].centroid_map);
}

TEST(FuseFrameTest, RejectsMasksThatDoNotFitTheirBox) {
  const Scene scene = MakeScene();
  segmentation::Instance bad = scene.instance;
  bad.mask = cv::Mat(3, 3, CV_8UC1, cv::Scalar(255));
  EXPECT_EQ(FuseFrame(scene.camera, scene.view, scene.cloud.view(), {bad}, FusionOptions{})
                .status()
                .code(),
            absl::StatusCode::kInvalidArgument);
  segmentation::Instance outside = scene.instance;
  outside.box.x = scene.camera.width - 2;
  EXPECT_FALSE(
      FuseFrame(scene.camera, scene.view, scene.cloud.view(), {outside}, FusionOptions{}).ok());
  FusionOptions options;
  options.min_cluster_points = 0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(NearestDepthClusterTest, NearestLargeEnoughClusterUpToAFruitDeep) {
  FusionOptions options;
  options.depth_gap_m = 0.04;
  options.min_cluster_points = 3;
  options.max_cluster_depth_m = 0.12;
  // A stray pair at 1.0, the fruit from 1.5 continuing into a leaf to 1.75, a wall at 2.0.
  std::vector<float> depths = {2.0f, 1.0f, 1.52f, 2.01f, 1.01f, 1.5f, 2.02f};
  for (float d = 1.54f; d <= 1.75f; d += 0.02f) depths.push_back(d);
  const std::vector<int> kept = NearestDepthCluster(depths, options);
  ASSERT_FALSE(kept.empty());
  EXPECT_FLOAT_EQ(depths[kept.front()], 1.5f);
  for (size_t i = 1; i < kept.size(); ++i) EXPECT_GE(depths[kept[i]], depths[kept[i - 1]]);
  EXPECT_LE(depths[kept.back()], 1.5f + 0.12f);
  EXPECT_GT(depths[kept.back()], 1.6f);

  // No cluster has three points: the largest, nearest first.
  const std::vector<int> fallback = NearestDepthCluster({3.0f, 1.0f, 2.0f, 2.01f}, options);
  ASSERT_EQ(fallback.size(), 2u);
  EXPECT_EQ(fallback[0], 2);
  EXPECT_TRUE(NearestDepthCluster({}, options).empty());
}

TEST(NearestDepthClusterTest, AShareOfFewPointsQualifiesASmallFruit) {
  FusionOptions options;
  options.min_cluster_points = 3;
  // A small fruit: two points at 1.50, a leaf behind it with four at 1.70.
  const std::vector<float> depths = {1.70f, 1.50f, 1.71f, 1.51f, 1.72f, 1.73f};
  std::vector<int> kept = NearestDepthCluster(depths, options);
  ASSERT_EQ(kept.size(), 4u);
  EXPECT_FLOAT_EQ(depths[kept.front()], 1.70f);
  options.min_cluster_fraction = 0.25;  // ceil(0.25 x 6) = 2 points suffice
  EXPECT_EQ(RequiredClusterPoints(6, options), 2u);
  kept = NearestDepthCluster(depths, options);
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_FLOAT_EQ(depths[kept.front()], 1.50f);
  // Many points: min_cluster_points rules; never below one point.
  EXPECT_EQ(RequiredClusterPoints(100, options), 3u);
  EXPECT_EQ(RequiredClusterPoints(0, options), 1u);
  options.min_cluster_fraction = 1.5;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace orchard::fusion
