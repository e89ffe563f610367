#include "tracking/projected_mask.h"

#include <gtest/gtest.h>

#include <random>

#include "synthetic_scene.h"

namespace orchard::tracking {
namespace {

using testing::Observe;
using testing::Sphere;
using testing::TestCamera;
using testing::ViewAt;

double BruteForceIoU(const cv::Size& image, const cv::Rect& box_a, const cv::Mat& mask_a,
                     const cv::Rect& box_b, const cv::Mat& mask_b) {
  cv::Mat a = cv::Mat::zeros(image, CV_8UC1);
  cv::Mat b = cv::Mat::zeros(image, CV_8UC1);
  mask_a.copyTo(a(box_a));
  mask_b.copyTo(b(box_b));
  const int inter = cv::countNonZero(a & b);
  const int uni = cv::countNonZero(a | b);
  return uni > 0 ? static_cast<double>(inter) / uni : 0.0;
}

cv::Mat RandomMask(std::mt19937& rng, const cv::Size& size, double fill) {
  std::bernoulli_distribution inside(fill);
  cv::Mat mask(size, CV_8UC1);
  for (int r = 0; r < size.height; ++r) {
    for (int c = 0; c < size.width; ++c) mask.at<uint8_t>(r, c) = inside(rng) ? 255 : 0;
  }
  return mask;
}

TEST(MaskIoUTest, MatchesBruteForceOnRandomMasks) {
  std::mt19937 rng(7);
  const cv::Size image(120, 90);
  std::uniform_int_distribution<int> size(1, 40);
  std::uniform_real_distribution<double> fill(0.0, 1.0);
  for (int trial = 0; trial < 300; ++trial) {
    const int wa = size(rng), ha = size(rng), wb = size(rng), hb = size(rng);
    const cv::Rect a(std::uniform_int_distribution<int>(0, image.width - wa)(rng),
                     std::uniform_int_distribution<int>(0, image.height - ha)(rng), wa, ha);
    const cv::Rect b(std::uniform_int_distribution<int>(0, image.width - wb)(rng),
                     std::uniform_int_distribution<int>(0, image.height - hb)(rng), wb, hb);
    const cv::Mat ma = RandomMask(rng, a.size(), fill(rng));
    const cv::Mat mb = RandomMask(rng, b.size(), fill(rng));
    EXPECT_NEAR(MaskIoU(a, ma, b, mb), BruteForceIoU(image, a, ma, b, mb), 1e-12)
        << "trial " << trial;
  }
}

TEST(MaskIoUTest, IdenticalDisjointAndEmpty) {
  const cv::Rect box(10, 10, 5, 4);
  const cv::Mat mask(box.size(), CV_8UC1, cv::Scalar(255));
  EXPECT_DOUBLE_EQ(MaskIoU(box, mask, box, mask), 1.0);
  EXPECT_DOUBLE_EQ(MaskIoU(box, mask, box + cv::Point(5, 0), mask), 0.0);
  EXPECT_DOUBLE_EQ(MaskIoU(cv::Rect(), cv::Mat(), cv::Rect(), cv::Mat()), 0.0);
  // Half-overlapping solid boxes: 10 shared of 30 pixels.
  EXPECT_NEAR(MaskIoU(box, mask, box + cv::Point(0, 2), mask), 10.0 / 30.0, 1e-12);
}

TEST(ProjectFootprintTest, HullMatchesTheTrueSphereMask) {
  const geometry::CameraModel camera = TestCamera();
  const fusion::CameraView view = ViewAt(0, 0.0);
  for (const Eigen::Vector3d& center :
       {Eigen::Vector3d(0.0, 0.0, 1.2), Eigen::Vector3d(0.5, -0.3, 1.1),
        Eigen::Vector3d(-0.2, 0.25, 1.6)}) {
    const Sphere sphere{center, 0.035};
    const fusion::Observation truth = Observe(camera, view, sphere);
    ASSERT_GT(truth.area_px, 100);
    for (int samples : {400, 60}) {
      const std::vector<Eigen::Vector3f> points =
          testing::FacingPoints(sphere, view.map_from_camera.translation(), samples);
      const ProjectedMask hull = ProjectFootprint(camera, view.map_from_camera, points);
      EXPECT_EQ(hull.area_px, cv::countNonZero(hull.mask));
      EXPECT_EQ(hull.mask.size(), hull.box.size());
      EXPECT_GT(MaskIoU(hull.box, hull.mask, truth.box, truth.mask), 0.8)
          << "samples " << samples << " centre " << center.transpose();
      FootprintOptions splat_options;
      splat_options.mode = FootprintMode::kSplats;
      const ProjectedMask splats =
          ProjectFootprint(camera, view.map_from_camera, points, splat_options);
      EXPECT_GT(MaskIoU(splats.box, splats.mask, truth.box, truth.mask), 0.6)
          << "samples " << samples << " centre " << center.transpose();
    }
  }
}

TEST(ProjectFootprintTest, FollowsThePose) {
  const geometry::CameraModel camera = TestCamera();
  const Sphere sphere{Eigen::Vector3d(0.3, 0.0, 1.2), 0.035};
  const std::vector<Eigen::Vector3f> points =
      testing::FacingPoints(sphere, Eigen::Vector3d(0.2, 0.0, 0.0), 400);
  for (int frame = 0; frame < 6; ++frame) {
    const fusion::CameraView view = ViewAt(frame, 0.0, 0.1);
    const fusion::Observation truth = Observe(camera, view, sphere);
    const ProjectedMask projected = ProjectFootprint(camera, view.map_from_camera, points);
    EXPECT_GT(MaskIoU(projected.box, projected.mask, truth.box, truth.mask), 0.8)
        << "frame " << frame;
  }
}

TEST(ProjectFootprintTest, BehindOutsideAndClipped) {
  const geometry::CameraModel camera = TestCamera();
  const geometry::Pose identity = geometry::Pose::Identity();
  const std::vector<Eigen::Vector3f> behind = {{0.0f, 0.0f, -1.0f}, {0.1f, 0.0f, -1.0f}};
  EXPECT_TRUE(ProjectFootprint(camera, identity, behind).empty());
  EXPECT_EQ(ProjectFootprint(camera, identity, behind).points_used, 0);
  const std::vector<Eigen::Vector3f> far_off_axis = {{50.0f, 0.0f, 1.0f}, {50.0f, 1.0f, 1.0f}};
  EXPECT_TRUE(ProjectFootprint(camera, identity, far_off_axis).empty());
  EXPECT_TRUE(ProjectFootprint(camera, identity, {}).empty());

  // A sphere across the left image border: the box is clipped to the image.
  const Sphere sphere{Eigen::Vector3d(-0.77, 0.0, 1.2), 0.05};
  const std::vector<Eigen::Vector3f> points =
      testing::FacingPoints(sphere, Eigen::Vector3d::Zero(), 400);
  const ProjectedMask clipped = ProjectFootprint(camera, identity, points);
  ASSERT_FALSE(clipped.empty());
  EXPECT_EQ(clipped.box.x, 0);
  EXPECT_EQ(clipped.box & cv::Rect(0, 0, camera.width, camera.height), clipped.box);
  const fusion::Observation truth = Observe(camera, fusion::CameraView{}, sphere);
  EXPECT_GT(MaskIoU(clipped.box, clipped.mask, truth.box, truth.mask), 0.75);
}

TEST(ProjectFootprintTest, SinglePointGivesASmallBlob) {
  const geometry::CameraModel camera = TestCamera();
  const std::vector<Eigen::Vector3f> one = {{0.0f, 0.0f, 1.0f}};
  const ProjectedMask mask = ProjectFootprint(camera, geometry::Pose::Identity(), one);
  ASSERT_FALSE(mask.empty());
  EXPECT_LE(mask.area_px, 9);
  EXPECT_TRUE(mask.box.contains(cv::Point(320, 240)) || mask.box.contains(cv::Point(319, 239)));
}

TEST(FootprintOptionsTest, Validate) {
  EXPECT_TRUE(FootprintOptions{}.Validate().ok());
  FootprintOptions bad;
  bad.min_splat_radius_px = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = {};
  bad.max_splat_radius_px = 0.1;
  EXPECT_FALSE(bad.Validate().ok());
  bad = {};
  bad.fov_margin = 0.5;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace orchard::tracking
