#include "refinement/reprojection_refinement.h"

#include <gtest/gtest.h>

#include <random>

namespace orchard::refinement {
namespace {

geometry::CameraModel TestCamera() {
  geometry::CameraModel camera;
  camera.width = 490;
  camera.height = 410;
  camera.fx = 480.0;
  camera.fy = 482.0;
  camera.cx = 247.0;
  camera.cy = 203.0;
  camera.k1 = -0.12;
  camera.k2 = 0.06;
  camera.p1 = 4e-4;
  camera.p2 = -3e-4;
  return camera;
}

// A camera walking along map x, 1.2 m in front of the canopy, looking along map +y.
geometry::Pose CameraAt(double x) {
  geometry::Pose pose = geometry::Pose::Identity();
  pose.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  pose.translation() = Eigen::Vector3d(x, 0.0, 0.0);
  return pose;
}

struct Scene {
  geometry::CameraModel camera = TestCamera();
  std::vector<fusion::CameraView> true_views;
  std::vector<fusion::CameraView> odometry_views;
  std::vector<Eigen::Vector3d> true_positions;
  std::vector<FruitTrack> fruits;
};

Eigen::Vector3d UniformVector(std::mt19937_64& rng, double half_width) {
  std::uniform_real_distribution<double> u(-half_width, half_width);
  return {u(rng), u(rng), u(rng)};
}

Scene MakeScene(int fruits, double pixel_noise, double initial_error_m, double pose_noise_m,
                double pose_noise_rad, uint64_t seed) {
  Scene scene;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 12; ++i) {
    fusion::CameraView view;
    view.frame = 100 + i;
    view.map_from_camera = CameraAt(0.1 * i);
    scene.true_views.push_back(view);
    geometry::Pose noisy = view.map_from_camera;
    noisy.translation() += pose_noise_m * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Vector3d w = pose_noise_rad * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng));
    noisy.linear() = noisy.linear() * Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
    view.map_from_camera = noisy;
    scene.odometry_views.push_back(view);
  }
  for (int j = 0; j < fruits; ++j) {
    const Eigen::Vector3d truth(0.2 + 0.7 * u(rng), 1.2 + 0.2 * u(rng), -0.3 + 0.6 * u(rng));
    scene.true_positions.push_back(truth);
    FruitTrack track;
    track.initial_position_map = truth + UniformVector(rng, initial_error_m);
    for (const fusion::CameraView& view : scene.true_views) {
      const auto pixel = geometry::Project(scene.camera, view.map_from_camera.inverse() * truth);
      if (!pixel || !geometry::InImage(scene.camera, *pixel)) continue;
      track.observations.push_back(
          {view.frame, *pixel + pixel_noise * Eigen::Vector2d(gauss(rng), gauss(rng)), 1.0});
    }
    scene.fruits.push_back(track);
  }
  return scene;
}

double MeanError(const std::vector<Eigen::Vector3d>& a, const std::vector<Eigen::Vector3d>& b) {
  double sum = 0.0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).norm();
  return sum / static_cast<double>(a.size());
}

std::vector<Eigen::Vector3d> Initial(const Scene& scene) {
  std::vector<Eigen::Vector3d> out;
  for (const FruitTrack& f : scene.fruits) out.push_back(f.initial_position_map);
  return out;
}

TEST(RefineOptionsTest, RejectsBadValues) {
  RefineOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.loss = "tukey-ish";
  EXPECT_FALSE(options.Validate().ok());
  options = RefineOptions();
  options.position_bound_m = -0.01;
  EXPECT_FALSE(options.Validate().ok());
  options = RefineOptions();
  options.pose_prior_translation_sigma_m = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  options = RefineOptions();
  options.num_threads = 0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(RefineTest, ReducesPositionErrorWithinTheBound) {
  const Scene scene = MakeScene(40, 0.5, 0.04, 0.003, 0.001, 7);
  RefineOptions options;
  options.num_threads = 2;
  const auto result =
      RefineFruitPositions(scene.camera, scene.odometry_views, scene.fruits, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const double before = MeanError(Initial(scene), scene.true_positions);
  const double after = MeanError(result->positions_map, scene.true_positions);
  std::printf("mean position error %.4f m -> %.4f m; %s\n", before, after,
              result->summary.brief_report.c_str());
  EXPECT_TRUE(result->summary.solved);
  EXPECT_TRUE(result->summary.usable);
  EXPECT_EQ(result->summary.fruits_refined, 40);
  EXPECT_EQ(result->summary.poses_refined, 12);
  EXPECT_LT(result->summary.final_cost, result->summary.initial_cost);
  EXPECT_GT(result->summary.iterations, 0);
  EXPECT_EQ(result->summary.linear_solver, "SPARSE_SCHUR");
  EXPECT_FALSE(result->summary.termination_type.empty());
  EXPECT_LT(after, 0.35 * before);
  EXPECT_LT(after, 0.01);
  for (size_t j = 0; j < scene.fruits.size(); ++j) {
    EXPECT_LT(result->fruits[j].final_rms_px, result->fruits[j].initial_rms_px);
    EXPECT_LT(result->fruits[j].final_rms_px, 1.5);
    const Eigen::Vector3d offset = result->positions_map[j] - scene.fruits[j].initial_position_map;
    EXPECT_LE(offset.cwiseAbs().maxCoeff(), options.position_bound_m + 1e-9);
  }
}

TEST(RefineTest, PositionNeverLeavesItsBox) {
  Scene scene = MakeScene(6, 0.3, 0.0, 0.0, 0.0, 11);
  // Fruit 0's observations come from a point 0.3 m away from its initial position.
  const Eigen::Vector3d far = scene.true_positions[0] + Eigen::Vector3d(0.3, -0.2, 0.25);
  scene.fruits[0].observations.clear();
  for (const fusion::CameraView& view : scene.true_views) {
    const auto pixel = geometry::Project(scene.camera, view.map_from_camera.inverse() * far);
    if (pixel && geometry::InImage(scene.camera, *pixel)) {
      scene.fruits[0].observations.push_back({view.frame, *pixel, 1.0});
    }
  }
  ASSERT_GE(scene.fruits[0].observations.size(), 3u);
  RefineOptions options;
  options.refine_poses = false;
  options.loss = "none";
  const auto result = RefineFruitPositions(scene.camera, scene.true_views, scene.fruits, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const Eigen::Vector3d offset = result->positions_map[0] - scene.fruits[0].initial_position_map;
  EXPECT_LE(offset.cwiseAbs().maxCoeff(), options.position_bound_m + 1e-9);
  EXPECT_TRUE(result->fruits[0].at_bound);
  // It moved towards the far point as far as the box allows.
  EXPECT_GT(offset.dot((far - scene.fruits[0].initial_position_map).normalized()), 0.04);
  for (size_t j = 1; j < scene.fruits.size(); ++j) EXPECT_FALSE(result->fruits[j].at_bound);
}

TEST(RefineTest, RobustLossResistsAnOutlierObservation) {
  Scene scene = MakeScene(1, 0.3, 0.03, 0.0, 0.0, 5);
  ASSERT_GE(scene.fruits[0].observations.size(), 8u);
  scene.fruits[0].observations[3].pixel += Eigen::Vector2d(70.0, -40.0);
  RefineOptions options;
  options.refine_poses = false;
  options.position_bound_m = 0.1;
  const auto robust = RefineFruitPositions(scene.camera, scene.true_views, scene.fruits, options);
  options.loss = "none";
  const auto plain = RefineFruitPositions(scene.camera, scene.true_views, scene.fruits, options);
  ASSERT_TRUE(robust.ok() && plain.ok());
  const double robust_error = (robust->positions_map[0] - scene.true_positions[0]).norm();
  const double plain_error = (plain->positions_map[0] - scene.true_positions[0]).norm();
  std::printf("outlier: huber error %.4f m, squared-loss error %.4f m\n", robust_error,
              plain_error);
  EXPECT_LT(robust_error, 0.006);
  EXPECT_GT(plain_error, 0.015);
  EXPECT_GT(plain_error, 3.0 * robust_error);
}

TEST(RefineTest, PoseRefinementAbsorbsOdometryNoiseAndStaysNearPrior) {
  const Scene scene = MakeScene(40, 0.3, 0.02, 0.01, 0.004, 21);
  RefineOptions options;
  options.pose_prior_translation_sigma_m = 0.02;
  options.pose_prior_rotation_sigma_rad = 0.01;
  options.refine_poses = false;
  const auto fixed =
      RefineFruitPositions(scene.camera, scene.odometry_views, scene.fruits, options);
  options.refine_poses = true;
  const auto free = RefineFruitPositions(scene.camera, scene.odometry_views, scene.fruits, options);
  ASSERT_TRUE(fixed.ok() && free.ok());
  double fixed_rms = 0.0, free_rms = 0.0;
  for (size_t j = 0; j < scene.fruits.size(); ++j) {
    fixed_rms += fixed->fruits[j].final_rms_px / scene.fruits.size();
    free_rms += free->fruits[j].final_rms_px / scene.fruits.size();
  }
  std::printf("mean per-fruit rms: poses fixed %.3f px, poses refined %.3f px\n", fixed_rms,
              free_rms);
  EXPECT_LT(free_rms, 0.7 * fixed_rms);
  for (size_t i = 0; i < scene.odometry_views.size(); ++i) {
    const Eigen::Vector3d moved = free->views[i].map_from_camera.translation() -
                                  scene.odometry_views[i].map_from_camera.translation();
    EXPECT_LT(moved.norm(), 0.06);
    EXPECT_EQ(free->views[i].frame, scene.odometry_views[i].frame);
  }
}

TEST(RefineTest, DegenerateInputIsNotAnError) {
  const geometry::CameraModel camera = TestCamera();
  const auto empty = RefineFruitPositions(camera, {}, {}, RefineOptions());
  ASSERT_TRUE(empty.ok());
  EXPECT_FALSE(empty->summary.solved);
  EXPECT_TRUE(empty->positions_map.empty());

  Scene scene = MakeScene(3, 0.3, 0.03, 0.0, 0.0, 3);
  scene.fruits[0].observations.resize(1);        // one observation: keeps X0
  scene.fruits[1].observations[0].frame = 9999;  // unknown frame: dropped
  scene.fruits[2].observations.clear();          // none
  const auto result =
      RefineFruitPositions(scene.camera, scene.true_views, scene.fruits, RefineOptions());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_FALSE(result->fruits[0].refined);
  EXPECT_EQ(result->positions_map[0], scene.fruits[0].initial_position_map);
  EXPECT_TRUE(result->fruits[1].refined);
  EXPECT_EQ(result->fruits[1].observations_used,
            static_cast<int>(scene.fruits[1].observations.size()) - 1);
  EXPECT_EQ(result->summary.observations_dropped, 1);
  EXPECT_FALSE(result->fruits[2].refined);
  EXPECT_EQ(result->positions_map[2], scene.fruits[2].initial_position_map);

  RefineOptions disabled;
  disabled.enabled = false;
  const auto off = RefineFruitPositions(scene.camera, scene.true_views, scene.fruits, disabled);
  ASSERT_TRUE(off.ok());
  EXPECT_FALSE(off->summary.solved);
  EXPECT_EQ(off->positions_map[1], scene.fruits[1].initial_position_map);

  std::vector<fusion::CameraView> duplicate = scene.true_views;
  duplicate.push_back(duplicate.front());
  EXPECT_FALSE(RefineFruitPositions(scene.camera, duplicate, scene.fruits, RefineOptions()).ok());
  Scene bad = scene;
  bad.fruits[1].initial_position_map.x() = std::nan("");
  EXPECT_FALSE(RefineFruitPositions(bad.camera, bad.true_views, bad.fruits, RefineOptions()).ok());
}

TEST(RefineTest, ZeroBoundKeepsPositions) {
  const Scene scene = MakeScene(5, 0.3, 0.03, 0.005, 0.002, 9);
  RefineOptions options;
  options.position_bound_m = 0.0;
  const auto result =
      RefineFruitPositions(scene.camera, scene.odometry_views, scene.fruits, options);
  ASSERT_TRUE(result.ok()) << result.status();
  for (size_t j = 0; j < scene.fruits.size(); ++j) {
    EXPECT_EQ(result->positions_map[j], scene.fruits[j].initial_position_map);
  }
}

}  // namespace
}  // namespace orchard::refinement
