#include "fusion/extrinsic_check.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <vector>

#include "test_util.h"

namespace orchard::fusion {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Sphere {
  Eigen::Vector3d center;
  double radius;
};

// Distance along the unit ray from the origin to the sphere's front, if hit.
std::optional<double> Hit(const Sphere& s, const Eigen::Vector3d& ray) {
  const double b = ray.dot(s.center);
  const double c = s.center.squaredNorm() - s.radius * s.radius;
  const double disc = b * b - c;
  if (disc < 0.0) return std::nullopt;
  return b - std::sqrt(disc);
}

// Fruit in front of a wall 3 m away, seen by a camera at the map origin (true pose identity);
// the LiDAR points are the first hits of random rays from the camera centre.
struct Scene {
  std::vector<Sphere> fruit;
  PointCloud points;
  std::vector<segmentation::Instance> masks;  // as the true camera sees the fruit
};

Scene MakeScene(const geometry::CameraModel& camera, std::mt19937& rng) {
  Scene scene;
  std::uniform_real_distribution<double> u(60.0, camera.width - 60.0);
  std::uniform_real_distribution<double> v(60.0, camera.height - 60.0);
  std::uniform_real_distribution<double> depth(1.4, 2.2);
  std::uniform_real_distribution<double> radius(0.03, 0.045);
  while (scene.fruit.size() < 25) {
    const Eigen::Vector3d ray = geometry::Unproject(camera, {u(rng), v(rng)});
    Sphere s{ray / ray.z() * depth(rng), radius(rng)};
    bool apart = true;
    for (const Sphere& o : scene.fruit) {
      const Eigen::Vector3d a = s.center / s.center.z(), b = o.center / o.center.z();
      if ((a - b).norm() < 1.6 * (s.radius / s.center.z() + o.radius / o.center.z())) {
        apart = false;
      }
    }
    if (apart) scene.fruit.push_back(s);
  }
  auto first_hit = [&](const Eigen::Vector3d& ray, int* which) {
    double best = 3.0 / ray.z();
    *which = -1;
    for (int k = 0; k < static_cast<int>(scene.fruit.size()); ++k) {
      if (std::optional<double> t = Hit(scene.fruit[k], ray); t && *t < best) {
        best = *t;
        *which = k;
      }
    }
    return best;
  };
  std::uniform_real_distribution<double> px(0.0, camera.width - 1.0);
  std::uniform_real_distribution<double> py(0.0, camera.height - 1.0);
  for (int i = 0; i < 150000; ++i) {
    const Eigen::Vector3d ray = geometry::Unproject(camera, {px(rng), py(rng)});
    int which = 0;
    const Eigen::Vector3d p = ray * first_hit(ray, &which);
    scene.points.x.push_back(static_cast<float>(p.x()));
    scene.points.y.push_back(static_cast<float>(p.y()));
    scene.points.z.push_back(static_cast<float>(p.z()));
    scene.points.t.push_back(0.0f);
  }
  for (int k = 0; k < static_cast<int>(scene.fruit.size()); ++k) {
    const Sphere& s = scene.fruit[k];
    const Eigen::Vector2d c = *geometry::Project(camera, s.center);
    const int r = static_cast<int>(std::ceil(1.3 * camera.fx * s.radius / s.center.z())) + 2;
    segmentation::Instance in;
    in.box =
        cv::Rect(static_cast<int>(c.x()) - r, static_cast<int>(c.y()) - r, 2 * r + 1, 2 * r + 1);
    in.mask = cv::Mat(in.box.size(), CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < in.box.height; ++y) {
      for (int x = 0; x < in.box.width; ++x) {
        const Eigen::Vector3d ray = geometry::Unproject(camera, {in.box.x + x, in.box.y + y});
        int which = 0;
        first_hit(ray, &which);
        if (which == k) {
          in.mask.at<uint8_t>(y, x) = 255;
          ++in.area_px;
        }
      }
    }
    scene.masks.push_back(in);
  }
  return scene;
}

// Independent scenes: each frame its own block.
ExtrinsicCheckOptions SceneOptions() {
  ExtrinsicCheckOptions o;
  o.block_frames = 1;
  o.min_masks = 100;
  return o;
}

// Runs the check on `frames` scenes with the camera's stated pose = true pose x `error`.
ExtrinsicCheckResult Check(const Eigen::Matrix3d& error, int frames,
                           const ExtrinsicCheckOptions& options = SceneOptions(),
                           const Eigen::Vector3d& shift_error = Eigen::Vector3d::Zero()) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  std::mt19937 rng(7);
  ExtrinsicCheck check(options);
  for (int f = 0; f < frames; ++f) {
    const Scene scene = MakeScene(camera, rng);
    CameraView view;
    view.frame = f;
    view.map_from_camera.linear() = error;
    view.map_from_camera.translation() = shift_error;
    const ProjectedPoints projected = ProjectPoints(camera, view.map_from_camera.inverse(),
                                                    scene.points.view(), ProjectionOptions{});
    check.AddFrame(camera, view, projected, scene.points.view(), scene.masks);
  }
  return check.Result();
}

TEST(MaskRingContrastTest, CountsRingPointsBehindEachMaskPoint) {
  // Ring points more than 2 cm behind: 1.0 has {1.5, 2.0}, 1.49 has {2.0}.
  EXPECT_DOUBLE_EQ(MaskRingContrast({1.0f, 1.49f}, {1.0f, 1.5f, 2.0f}, 0.02, 2), 3.0 / 6.0);
  EXPECT_DOUBLE_EQ(MaskRingContrast({1.0f, 1.0f}, {3.0f, 3.0f}, 0.02, 2), 1.0);
  EXPECT_DOUBLE_EQ(MaskRingContrast({2.0f, 2.0f}, {1.0f, 2.01f}, 0.02, 2), 0.0);
  EXPECT_DOUBLE_EQ(MaskRingContrast({1.0f}, {2.0f, 2.0f}, 0.02, 2), -1.0);
  EXPECT_DOUBLE_EQ(MaskRingContrast({1.0f, 1.0f}, {2.0f}, 0.02, 2), -1.0);
}

TEST(ExtrinsicCheckTest, ExactRotationPeaksAtTheStatedPose) {
  const ExtrinsicCheckResult r = Check(Eigen::Matrix3d::Identity(), 10);
  EXPECT_EQ(r.frames, 10);
  EXPECT_GE(r.masks_kept, 200);
  EXPECT_GE(r.masks, 100);  // the larger half
  EXPECT_TRUE(r.checked);
  EXPECT_FALSE(r.inconsistent) << r.BriefReport();
  EXPECT_LT(r.best_turn_deg.norm(), 0.1) << r.BriefReport();
  EXPECT_GT(r.score_stated, 0.8) << r.BriefReport();
}

TEST(ExtrinsicCheckTest, FindsTheTurnThatUndoesARotatedCalibration) {
  const Eigen::Vector3d axis = Eigen::Vector3d(1.0, -1.0, 0.5).normalized();
  const Eigen::Matrix3d error = Eigen::AngleAxisd(0.5 * kDeg, axis).matrix();
  const ExtrinsicCheckResult r = Check(error, 10);
  EXPECT_TRUE(r.inconsistent) << r.BriefReport();
  EXPECT_FALSE(r.at_search_limit);
  const Eigen::Vector3d expected = -0.5 * axis;  // stated x turn = true: turn = error^-1
  EXPECT_LT((r.best_turn_deg - expected).norm(), 0.12)
      << r.BriefReport() << " expected " << expected.transpose();
  EXPECT_GT(r.z, 4.0);
}

// A camera stated 2 cm off sideways: a turn alone fits the fruit at one depth only; with the
// shift searched the fit is near the truth at every depth.
TEST(ExtrinsicCheckTest, FindsTheShiftOfAShiftedCamera) {
  const Eigen::Vector3d error(0.02, -0.01, 0.0);
  ExtrinsicCheckOptions o = SceneOptions();
  o.max_time_offset_s = 0.0;  // the scenes do not move
  const ExtrinsicCheckResult turned = Check(Eigen::Matrix3d::Identity(), 10, o, error);
  o.max_shift_m = 0.04;
  const ExtrinsicCheckResult moved = Check(Eigen::Matrix3d::Identity(), 10, o, error);
  EXPECT_TRUE(turned.inconsistent) << turned.BriefReport();
  EXPECT_TRUE(moved.inconsistent) << moved.BriefReport();
  EXPECT_EQ(turned.best_shift_m.norm(), 0.0);
  EXPECT_GT(moved.score_best, turned.score_best) << moved.BriefReport();
  // Where a point of a fruit at 1.4 m and at 2.2 m lands, with the found correction, against
  // where it truly lands: map_from_stated = [I | error], the found camera = stated x [R | s].
  const geometry::CameraModel camera = testing::DistortedCamera();
  auto pixel_error = [&](const ExtrinsicCheckResult& r, double depth) {
    const Eigen::Vector3d w = r.best_turn_deg * kDeg;
    geometry::Pose found = geometry::Pose::Identity();
    if (w.norm() > 0) found.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).matrix();
    found.translation() = r.best_shift_m;
    geometry::Pose stated = geometry::Pose::Identity();
    stated.translation() = error;
    const Eigen::Vector3d p(0.1, -0.05, depth);  // in the true camera
    const Eigen::Vector3d seen = (stated * found).inverse() * p;
    return (*geometry::Project(camera, seen) - *geometry::Project(camera, p)).norm();
  };
  for (double depth : {1.4, 2.2}) {
    SCOPED_TRACE(depth);
    EXPECT_LT(pixel_error(moved, depth), 1.5) << moved.BriefReport();
    EXPECT_LT(pixel_error(moved, depth), pixel_error(turned, depth) + 0.5);
  }
  EXPECT_NEAR(moved.best_shift_m.x(), -0.02, 0.008) << moved.BriefReport();
  EXPECT_NEAR(moved.best_shift_m.y(), 0.01, 0.008) << moved.BriefReport();
}

// A moving camera whose images are stamped `late_s` after their exposure: at the stamp it has
// moved on by its velocity times that. The velocity changes from frame to frame, so no one turn
// or shift fits every frame.
ExtrinsicCheckResult CheckMovingCamera(double late_s, const ExtrinsicCheckOptions& options) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  std::mt19937 rng(11);
  ExtrinsicCheck check(options);
  for (int f = 0; f < 12; ++f) {
    const Scene scene = MakeScene(camera, rng);
    CameraMotion motion;
    motion.velocity = Eigen::Vector3d(0.0, f % 2 == 0 ? 1.2 : -0.4, 0.0);
    CameraView view;
    view.frame = f;
    view.map_from_camera.translation() = motion.velocity * late_s;
    const ProjectedPoints projected = ProjectPoints(camera, view.map_from_camera.inverse(),
                                                    scene.points.view(), ProjectionOptions{});
    check.AddFrame(camera, view, projected, scene.points.view(), scene.masks, motion);
  }
  return check.Result();
}

TEST(ExtrinsicCheckTest, FindsTheTimeOffsetOfALateCamera) {
  ExtrinsicCheckOptions o = SceneOptions();
  o.max_time_offset_s = 0.0;
  const ExtrinsicCheckResult turned = CheckMovingCamera(0.03, o);
  o.max_time_offset_s = 0.05;
  const ExtrinsicCheckResult timed = CheckMovingCamera(0.03, o);
  EXPECT_TRUE(timed.inconsistent) << timed.BriefReport();
  EXPECT_NEAR(timed.best_time_offset_s, 0.03, 0.005) << timed.BriefReport();
  EXPECT_LT(timed.best_turn_deg.norm(), 0.15) << timed.BriefReport();
  EXPECT_GT(timed.score_best, turned.score_best + 0.02) << turned.BriefReport();
  EXPECT_EQ(turned.best_time_offset_s, 0.0);
  // Stamped on time: nothing found, and no moves along a ridge tried.
  const ExtrinsicCheckResult exact = CheckMovingCamera(0.0, o);
  EXPECT_FALSE(exact.inconsistent) << exact.BriefReport();
  EXPECT_LT(std::abs(exact.best_time_offset_s), 0.004) << exact.BriefReport();
  ExtrinsicCheckOptions no_ridge = o;
  no_ridge.ridge_moves = false;
  EXPECT_EQ(CheckMovingCamera(0.0, no_ridge).evaluations, exact.evaluations);
  // Late: the ridge moves run, and end no worse.
  const ExtrinsicCheckResult coordinates_only = CheckMovingCamera(0.03, no_ridge);
  EXPECT_GT(timed.evaluations, coordinates_only.evaluations);
  EXPECT_GE(timed.score_best, coordinates_only.score_best);
}

TEST(ExtrinsicCheckTest, ThreadsScoreAsOneThreadDoes) {
  ExtrinsicCheckOptions o = SceneOptions();
  const ExtrinsicCheckResult one = CheckMovingCamera(0.03, o);
  for (int threads : {2, 3, 8}) {
    o.threads = threads;
    const ExtrinsicCheckResult many = CheckMovingCamera(0.03, o);
    EXPECT_EQ(many.score_stated, one.score_stated) << threads;
    EXPECT_EQ(many.score_best, one.score_best) << threads;
    EXPECT_EQ(many.z, one.z) << threads;
    EXPECT_EQ(many.best_turn_deg, one.best_turn_deg) << threads;
    EXPECT_EQ(many.best_time_offset_s, one.best_time_offset_s) << threads;
    EXPECT_EQ(many.evaluations, one.evaluations) << threads;
  }
  EXPECT_GT(one.masks, 128);  // enough masks for 3 threads (64 a thread at least)
}

TEST(ExtrinsicCheckTest, SmallErrorIsReportedButNotWarned) {
  const Eigen::Matrix3d error = Eigen::AngleAxisd(0.15 * kDeg, Eigen::Vector3d::UnitY()).matrix();
  const ExtrinsicCheckResult r = Check(error, 10);
  EXPECT_FALSE(r.inconsistent) << r.BriefReport();
  EXPECT_NEAR(r.best_turn_deg.y(), -0.15, 0.08) << r.BriefReport();
}

TEST(ExtrinsicCheckTest, TooFewMasksAreNotJudged) {
  const Eigen::Matrix3d error = Eigen::AngleAxisd(0.8 * kDeg, Eigen::Vector3d::UnitX()).matrix();
  const ExtrinsicCheckResult r = Check(error, 2);
  EXPECT_FALSE(r.checked);
  EXPECT_FALSE(r.inconsistent);
  EXPECT_NE(r.BriefReport().find("too few masks"), std::string::npos);
}

TEST(ExtrinsicCheckTest, KeepsAtMostMaxMasksSpreadOverTheFrames) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  std::mt19937 rng(11);
  ExtrinsicCheckOptions o;
  o.every_n_frames = 3;
  o.max_masks = 60;
  ExtrinsicCheck check(o);
  int handed = 0;
  for (int64_t n = 0; n < 24; ++n) {
    if (!check.Wants(n)) continue;
    const Scene scene = MakeScene(camera, rng);
    const ProjectedPoints projected =
        ProjectPoints(camera, geometry::Pose::Identity(), scene.points.view(), {});
    check.AddFrame(camera, CameraView{}, projected, scene.points.view(), scene.masks);
    ++handed;
  }
  // 25 fruit a frame: frames 0, 3, 6 fill the cap, then every 6th, then every 12th frame.
  EXPECT_LE(check.masks().size(), 60u);
  EXPECT_GE(check.masks().size(), 20u);
  EXPECT_LT(handed, 8);
  EXPECT_FALSE(check.Wants(3));
  int last_frame = 0;
  for (const ExtrinsicMaskSample& m : check.masks()) {
    EXPECT_FALSE(m.points.empty());
    last_frame = std::max(last_frame, m.frame);
  }
  EXPECT_EQ(check.Result().frames, last_frame + 1);
  EXPECT_EQ(check.ScoredMasks(), check.Result().masks);
  EXPECT_EQ(check.CanJudge(), check.Result().checked);
  EXPECT_GT(check.ScoredMasks(), 0);
  o.enabled = false;
  EXPECT_FALSE(ExtrinsicCheck(o).Wants(0));
}

TEST(ExtrinsicCheckTest, ScoreFallsAsTheCameraTurnsOffTheFruit) {
  const geometry::CameraModel camera = testing::DistortedCamera();
  std::mt19937 rng(3);
  ExtrinsicCheck check;
  for (int f = 0; f < 4; ++f) {
    const Scene scene = MakeScene(camera, rng);
    const ProjectedPoints projected =
        ProjectPoints(camera, geometry::Pose::Identity(), scene.points.view(), {});
    check.AddFrame(camera, CameraView{}, projected, scene.points.view(), scene.masks);
  }
  double previous = check.Score(Eigen::Vector3d::Zero());
  for (double a : {0.25, 0.5, 0.75, 1.0}) {
    const double v = check.Score(Eigen::Vector3d(a, 0.0, 0.0));
    EXPECT_LT(v, previous) << a;
    previous = v;
  }
  std::vector<double> per_block;
  check.Score(Eigen::Vector3d::Zero(), &per_block);
  EXPECT_EQ(per_block.size(), 1u);  // 4 frames, blocks of 5
}

TEST(ExtrinsicCheckOptionsTest, ValidateRejectsBadValues) {
  EXPECT_TRUE(ExtrinsicCheckOptions{}.Validate().ok());
  ExtrinsicCheckOptions o;
  o.final_step_deg = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.max_angle_deg = 0.2;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.every_n_frames = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.ring_px = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.threads = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.min_area_quantile = 1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.block_frames = 0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.max_points_per_mask = 3;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.max_shift_m = -0.01;
  EXPECT_FALSE(o.Validate().ok());
  o.max_shift_m = 0.5;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.warn_shift_m = 0.0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.max_time_offset_s = 1.0;
  EXPECT_FALSE(o.Validate().ok());
  o = {};
  o.warn_time_offset_s = 0.0;
  EXPECT_FALSE(o.Validate().ok());
}

}  // namespace
}  // namespace orchard::fusion
