#include "localize/localizer.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <optional>

#include "common/base/status_macros.h"
#include "localize/options_table.h"
#include "tests/unit/localize/synthetic_scene.h"

namespace orchard::localize {
namespace {

using testing::MakeScene;
using testing::SceneOptions;
using testing::SyntheticScene;

LocalizeOptions MaskOptions() {
  LocalizeOptions o;
  o.segmentation.backend = "masks";
  o.pipeline.threads = 1;
  // The scene is a wall and floating spheres: scan-to-map registration is degenerate along the
  // wall there (tested on structured scenes in tests/unit/fusion/pose_corrector_test.cc).
  o.pose_correction.enabled = false;
  return o;
}

// The scene fed to a localizer with `options`, finished.
LocalizeResult Localize(const SyntheticScene& scene, const LocalizeOptions& options) {
  auto localizer = SessionLocalizer::Create(options);
  EXPECT_TRUE(localizer.ok()) << localizer.status();
  if (!localizer.ok()) return {};
  EXPECT_TRUE(testing::Feed(scene, localizer->get()).ok());
  auto result = (*localizer)->Finish(nullptr);
  EXPECT_TRUE(result.ok()) << result.status();
  return result.ok() ? *std::move(result) : LocalizeResult{};
}

// Each true fruit's nearest estimate, or -1 when none is within 5 cm.
std::vector<int> MatchFruits(const SyntheticScene& scene, const LocalizeResult& result) {
  std::vector<int> match;
  for (const testing::SceneFruit& f : scene.fruits) {
    int best = -1;
    double best_d = 0.05;
    for (size_t i = 0; i < result.fruits.size(); ++i) {
      const double d = (result.fruits[i].position - f.center).norm();
      if (d < best_d) {
        best_d = d;
        best = static_cast<int>(i);
      }
    }
    match.push_back(best);
  }
  return match;
}

TEST(SessionLocalizerTest, CountsLocatesAndSizesEverySphere) {
  const SyntheticScene scene = MakeScene();
  auto localizer = SessionLocalizer::Create(MaskOptions());
  ASSERT_TRUE(localizer.ok()) << localizer.status();
  ASSERT_TRUE(testing::Feed(scene, localizer->get()).ok());
  std::vector<std::string> stages;
  auto result = (*localizer)->Finish([&](const std::string& s, double) {
    stages.push_back(s);
    return absl::OkStatus();
  });
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->summary.frames_processed, static_cast<int64_t>(scene.frames.size()));
  EXPECT_EQ(result->fruits.size(), scene.fruits.size()) << result->summary.BriefReport();
  const std::vector<int> match = MatchFruits(scene, *result);
  for (size_t i = 0; i < scene.fruits.size(); ++i) {
    ASSERT_GE(match[i], 0) << "fruit " << i << " not found";
    const LocalizedFruit& f = result->fruits[match[i]];
    EXPECT_LT((f.position - scene.fruits[i].center).norm(), 0.015) << "fruit " << i;
    ASSERT_TRUE(f.diameter_m.has_value()) << "fruit " << i;
    EXPECT_NEAR(*f.diameter_m, 2 * scene.fruits[i].radius, 0.006) << "fruit " << i;
    EXPECT_GE(f.observations.size(), 4u);
  }
  EXPECT_FALSE(stages.empty());
  EXPECT_GT(result->summary.stage_seconds.count("refine"), 0u);
  EXPECT_NEAR(result->summary.walk_speed_mps, SceneOptions{}.speed_mps, 0.01);
}

// The synthetic scene localized with the camera's rig adjusted by `rig`, the stated camera
// having been moved by `stated_error` (its own axes) from the true one it is rendered with.
absl::StatusOr<LocalizeResult> RunWithStatedCamera(const geometry::Pose& stated_error,
                                                   const LocalizeOptions::RigAdjustment& rig) {
  SceneOptions so;
  so.fruits = 30;
  SyntheticScene scene = MakeScene(so);
  scene.rig.body_from_camera = scene.rig.body_from_camera * stated_error;
  LocalizeOptions o = MaskOptions();
  o.extrinsic_check.every_n_frames = 1;
  o.extrinsic_check.min_masks = 100;
  o.rig = rig;
  auto localizer = SessionLocalizer::Create(o);
  if (!localizer.ok()) return localizer.status();
  ORCHARD_RETURN_IF_ERROR(testing::Feed(scene, localizer->get()));
  return (*localizer)->Finish();
}

// The stated camera rotation off by `error_deg` about a fixed axis, turned by `turn_deg`.
absl::StatusOr<LocalizeResult> RunWithExtrinsicError(double error_deg,
                                                     const Eigen::Vector3d& turn_deg = {0, 0, 0}) {
  geometry::Pose error = geometry::Pose::Identity();
  error.linear() =
      Eigen::AngleAxisd(error_deg * M_PI / 180.0, Eigen::Vector3d(1.0, 1.0, 0.0).normalized())
          .matrix();
  LocalizeOptions::RigAdjustment rig;
  rig.camera_turn_x_deg = turn_deg.x();
  rig.camera_turn_y_deg = turn_deg.y();
  rig.camera_turn_z_deg = turn_deg.z();
  return RunWithStatedCamera(error, rig);
}

// The stated camera `error_m` off along its own axes, shifted by `shift_m`.
absl::StatusOr<LocalizeResult> RunWithShiftedCamera(const Eigen::Vector3d& error_m,
                                                    const Eigen::Vector3d& shift_m) {
  geometry::Pose error = geometry::Pose::Identity();
  error.translation() = error_m;
  LocalizeOptions::RigAdjustment rig;
  rig.camera_shift_x_m = shift_m.x();
  rig.camera_shift_y_m = shift_m.y();
  rig.camera_shift_z_m = shift_m.z();
  return RunWithStatedCamera(error, rig);
}

bool WarnsOfExtrinsic(const LocalizeSummary& s) {
  for (const std::string& w : s.warnings) {
    if (w.find("LiDAR-camera extrinsic looks off") != std::string::npos) return true;
  }
  return false;
}

TEST(SessionLocalizerTest, ExtrinsicCheckWarnsOfARotatedCameraOnly) {
  const absl::StatusOr<LocalizeResult> exact = RunWithExtrinsicError(0.0);
  ASSERT_TRUE(exact.ok()) << exact.status();
  EXPECT_NE(exact->summary.extrinsic_check.find("masks scored"), std::string::npos)
      << exact->summary.extrinsic_check;
  EXPECT_FALSE(WarnsOfExtrinsic(exact->summary)) << exact->summary.extrinsic_check;
  EXPECT_GT(exact->summary.stage_seconds.count("stream.extrinsic_check"), 0u);

  const absl::StatusOr<LocalizeResult> rotated = RunWithExtrinsicError(0.7);
  ASSERT_TRUE(rotated.ok()) << rotated.status();
  EXPECT_TRUE(WarnsOfExtrinsic(rotated->summary)) << rotated->summary.extrinsic_check;
}

TEST(SessionLocalizerTest, RigTurnUndoesARotatedCalibration) {
  const absl::StatusOr<LocalizeResult> rotated = RunWithExtrinsicError(0.7);
  ASSERT_TRUE(rotated.ok()) << rotated.status();
  ASSERT_TRUE(rotated->extrinsic_check.has_value());
  const Eigen::Vector3d found = rotated->extrinsic_check->best_turn_deg;
  const absl::StatusOr<LocalizeResult> turned = RunWithExtrinsicError(0.7, found);
  ASSERT_TRUE(turned.ok()) << turned.status();
  EXPECT_FALSE(WarnsOfExtrinsic(turned->summary)) << turned->summary.extrinsic_check;
  EXPECT_LT(turned->extrinsic_check->best_turn_deg.norm(), 0.15) << turned->summary.extrinsic_check;
  EXPECT_GT(turned->extrinsic_check->score_stated, rotated->extrinsic_check->score_stated);
}

TEST(SessionLocalizerTest, RigShiftUndoesAShiftedCalibration) {
  const Eigen::Vector3d error(0.03, 0.0, 0.0);
  const absl::StatusOr<LocalizeResult> exact = RunWithShiftedCamera({0, 0, 0}, {0, 0, 0});
  const absl::StatusOr<LocalizeResult> shifted = RunWithShiftedCamera(error, {0, 0, 0});
  const absl::StatusOr<LocalizeResult> undone = RunWithShiftedCamera(error, -error);
  ASSERT_TRUE(exact.ok() && shifted.ok() && undone.ok());
  ASSERT_TRUE(exact->extrinsic_check && shifted->extrinsic_check && undone->extrinsic_check);
  EXPECT_LT(shifted->extrinsic_check->score_stated, exact->extrinsic_check->score_stated - 0.05)
      << shifted->summary.extrinsic_check;
  EXPECT_NEAR(undone->extrinsic_check->score_stated, exact->extrinsic_check->score_stated, 0.005);
  EXPECT_FALSE(WarnsOfExtrinsic(undone->summary)) << undone->summary.extrinsic_check;
}

TEST(SessionLocalizerTest, SmallFruitRulesReplaceTheFrameCountsInSessionsOfSmallMasks) {
  // The visibility rule asks for more well-seen masks than any fruit has; the small-fruit rules
  // ask for 3. They apply only where the session's median apparent diameter is at most the gate.
  const SyntheticScene scene = MakeScene();
  auto run = [&](double gate_m) {
    LocalizeOptions o = MaskOptions();
    o.pipeline.min_visible_frames = 1000;
    o.small_fruit.max_session_diameter_m = gate_m;
    o.small_fruit.min_visible_frames = 3;
    return Localize(scene, o);
  };
  const LocalizeResult large = run(0.02);  // the scene's fruits are larger
  EXPECT_FALSE(large.summary.small_fruit_rules);
  EXPECT_GT(large.summary.median_mask_px, 10.0);
  EXPECT_GT(large.summary.median_apparent_diameter_m, 0.02);
  EXPECT_LT(large.summary.median_apparent_diameter_m, 0.2);
  EXPECT_TRUE(large.fruits.empty()) << large.summary.BriefReport();
  const LocalizeResult off = run(0.0);
  EXPECT_FALSE(off.summary.small_fruit_rules);
  EXPECT_TRUE(off.fruits.empty());
  const LocalizeResult small = run(1.0);
  EXPECT_TRUE(small.summary.small_fruit_rules);
  EXPECT_EQ(small.fruits.size(), scene.fruits.size()) << small.summary.BriefReport();
  EXPECT_NE(small.summary.BriefReport().find("(small-fruit rules)"), std::string::npos);
}

TEST(SessionLocalizerTest, MissedFramesCountAsSeenWhenTheDetectorMissesOften) {
  // 12 fruit in view for much of an 8 s walk: about 110 steps, so the test asks for 50 (a session
  // of an orchard row has thousands; the default asks for 400).
  auto run = [&](double miss, double fill_from, int min_steps) {
    SceneOptions scene_options;
    scene_options.mask_miss_rate = miss;
    scene_options.duration_s = 8.0;
    const SyntheticScene scene = MakeScene(scene_options);
    LocalizeOptions o = MaskOptions();
    o.missed_frames.fill_from_miss_rate = fill_from;
    o.missed_frames.min_steps = min_steps;
    return Localize(scene, o);
  };
  const int min_steps = 50;
  const double from = LocalizeOptions().missed_frames.fill_from_miss_rate;
  const LocalizeResult clean = run(0.0, from, min_steps);
  EXPECT_DOUBLE_EQ(clean.summary.estimated_miss_rate, 0.0);
  EXPECT_FALSE(clean.summary.missed_frames_filled);
  // A detector that misses nothing: one more well-seen mask is asked for, and each of the
  // scene's 12 fruit has it.
  EXPECT_TRUE(clean.summary.more_visible_frames);
  EXPECT_NE(clean.summary.BriefReport().find("(one more well-seen mask asked)"), std::string::npos);
  SceneOptions clean_options;
  clean_options.duration_s = 8.0;
  const SyntheticScene clean_scene = MakeScene(clean_options);
  for (int match : MatchFruits(clean_scene, clean))
    EXPECT_GE(match, 0) << clean.summary.BriefReport();
  const LocalizeResult filled = run(0.35, from, min_steps);
  EXPECT_GT(filled.summary.estimated_miss_rate, std::max(0.2, from))
      << filled.summary.BriefReport();
  EXPECT_GE(filled.summary.miss_rate_steps, min_steps) << filled.summary.BriefReport();
  EXPECT_TRUE(filled.summary.missed_frames_filled);
  EXPECT_FALSE(filled.summary.more_visible_frames);
  EXPECT_NE(filled.summary.BriefReport().find("(missed frames filled)"), std::string::npos);
  const LocalizeResult off = run(0.35, 0.0, min_steps);
  EXPECT_FALSE(off.summary.missed_frames_filled);
  EXPECT_NEAR(off.summary.estimated_miss_rate, filled.summary.estimated_miss_rate, 1e-12);
  EXPECT_GT(filled.fruits.size(), off.fruits.size()) << off.summary.BriefReport();
  EXPECT_LE(filled.fruits.size(), clean.fruits.size());
  // Too few steps to tell: the same misses, nothing filled.
  const LocalizeResult small = run(0.35, from, filled.summary.miss_rate_steps + 1);
  EXPECT_FALSE(small.summary.missed_frames_filled);
  EXPECT_EQ(small.fruits.size(), off.fruits.size());
}

TEST(OptionsTableTest, MissedFramesKeysAreSetAndValidated) {
  LocalizeOptions o;
  ASSERT_TRUE(ApplyOptionsJson({{"missed_frames.fill_from_miss_rate", 0.3}}, &o).ok());
  EXPECT_DOUBLE_EQ(o.missed_frames.fill_from_miss_rate, 0.3);
  EXPECT_EQ(ApplyOptionsJson({{"missed_frames.fill_from_miss_rate", 1.5}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ApplyOptionsJson({{"missed_frames.filled_gap_frames", 0}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ApplyOptionsJson({{"missed_frames.min_steps", -1}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ApplyOptionsJson({{"missed_frames.more_visible_below_miss_rate", -0.1}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(OptionsTableTest, OdometryKeysAreSetAndValidated) {
  LocalizeOptions o;
  EXPECT_EQ(o.odometry_source, "topic");
  ASSERT_TRUE(ApplyOptionsJson({{"odometry.source", "lidar"},
                                {"odometry.lidar.use_gyro", false},
                                {"odometry.lidar.scan_voxel_m", 0.06}},
                               &o)
                  .ok());
  EXPECT_EQ(o.odometry_source, "lidar");
  EXPECT_FALSE(o.lidar_odometry.use_gyro);
  EXPECT_DOUBLE_EQ(o.lidar_odometry.registration.scan_voxel_m, 0.06);
  const absl::Status bad = ApplyOptionsJson({{"odometry.source", "gps"}}, &o);
  EXPECT_EQ(bad.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(bad.message()).find("odometry.source"), std::string::npos) << bad;
  EXPECT_EQ(ApplyOptionsJson({{"odometry.lidar.gyro_prior_rotation_rad", -1.0}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(SessionLocalizerTest, WithoutDepthGatingTheWallPullsFruitsBack) {
  const SyntheticScene scene = MakeScene();
  LocalizeOptions o = MaskOptions();
  o.fusion.depth_gating = false;
  o.pipeline.position = "centroid";
  o.refinement.enabled = false;
  auto localizer = SessionLocalizer::Create(o);
  ASSERT_TRUE(localizer.ok());
  ASSERT_TRUE(testing::Feed(scene, localizer->get()).ok());
  auto result = (*localizer)->Finish();
  ASSERT_TRUE(result.ok()) << result.status();
  // Mask edges leak onto the wall behind: with every point in the mask, centroids move back.
  double mean_z_error = 0;
  int n = 0;
  for (const testing::SceneFruit& f : scene.fruits) {
    for (const LocalizedFruit& e : result->fruits) {
      if ((e.position.head<2>() - f.center.head<2>()).norm() < 0.03) {
        mean_z_error += e.position.z() - f.center.z();
        ++n;
      }
    }
  }
  ASSERT_GT(n, 0);
  EXPECT_GT(mean_z_error / n, 0.0);
}

TEST(SessionLocalizerTest, NoFramesIsAnError) {
  auto localizer = SessionLocalizer::Create(MaskOptions());
  ASSERT_TRUE(localizer.ok());
  auto result = (*localizer)->Finish();
  EXPECT_FALSE(result.ok());
}

TEST(SessionLocalizerTest, FramesBeforeCalibrationAreSkippedAndCounted) {
  const SyntheticScene scene = MakeScene();
  auto localizer = SessionLocalizer::Create(MaskOptions());
  ASSERT_TRUE(localizer.ok());
  ASSERT_TRUE((*localizer)->AddFrame(scene.frames[0]).ok());
  ASSERT_TRUE(testing::Feed(scene, localizer->get()).ok());
  auto result = (*localizer)->Finish();
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->summary.frames_skipped.at("no camera calibration yet"), 1);
}

TEST(SessionLocalizerTest, FramesWhileTheCameraTurnsFastAreSkippedWhenAsked) {
  SyntheticScene scene = MakeScene();
  // From t = 102.5 s on, the walk turns about the vertical at 30 deg/s.
  constexpr double kTurnFrom = 102.5, kRateDps = 30.0;
  for (fusion::PoseSample& p : scene.poses) {
    const double dt = std::max(0.0, p.stamp_s - kTurnFrom);
    p.map_from_body.linear() =
        Eigen::AngleAxisd(kRateDps * M_PI / 180.0 * dt, Eigen::Vector3d::UnitZ())
            .toRotationMatrix();
  }
  // CameraMotionAt differences the poses 50 ms either side of the image.
  int64_t turning = 0, near_start = 0;
  for (const fusion::CameraFrame& f : scene.frames) {
    if (f.stamp_s >= kTurnFrom + 0.05)
      ++turning;
    else if (f.stamp_s > kTurnFrom - 0.05)
      ++near_start;
  }
  ASSERT_GT(turning, 0);
  auto skipped = [&](double max_rate_dps) -> int64_t {
    LocalizeOptions options = MaskOptions();
    options.pipeline.max_turn_rate_dps = max_rate_dps;
    auto localizer = SessionLocalizer::Create(options);
    EXPECT_TRUE(localizer.ok());
    EXPECT_TRUE(testing::Feed(scene, localizer->get()).ok());
    auto result = (*localizer)->Finish();
    EXPECT_TRUE(result.ok()) << result.status();
    if (!result.ok()) return -1;
    const auto& s = result->summary.frames_skipped;
    const auto it = s.find("camera turning faster than pipeline.max_turn_rate_dps");
    return it == s.end() ? 0 : it->second;
  };
  EXPECT_EQ(skipped(0.0), 0);  // off by default
  const int64_t at_20 = skipped(20.0);
  EXPECT_GE(at_20, turning);
  EXPECT_LE(at_20, turning + near_start);
  EXPECT_EQ(skipped(40.0), 0);
  LocalizeOptions invalid;
  invalid.pipeline.max_turn_rate_dps = -1.0;
  EXPECT_FALSE(invalid.Validate().ok());
}

TEST(SessionLocalizerTest, GpsFixesGeoreferenceTheMap) {
  testing::SceneOptions so;
  so.duration_s = 14.0;  // 7 m of track
  const SyntheticScene scene = MakeScene(so);
  const geometry::LocalTangentPlane plane({40.157, -76.307, 110.0});
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();
  enu_from_map.linear() = Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  enu_from_map.translation() = Eigen::Vector3d(5.0, -3.0, 2.0);
  auto localizer = SessionLocalizer::Create(MaskOptions());
  ASSERT_TRUE(localizer.ok());
  // Fixes at 5 Hz over the poses' span, one more after it (unused), in the stream before the
  // poses that cover them.
  int fed = 0;
  for (const fusion::PoseSample& p : scene.poses) {
    if (fed++ % 2) continue;
    const Eigen::Vector3d enu = enu_from_map * p.map_from_body.translation();
    ASSERT_TRUE((*localizer)->AddGps({p.stamp_s, plane.ToGeodetic(enu)}).ok());
  }
  ASSERT_TRUE((*localizer)->AddGps({scene.poses.back().stamp_s + 5.0, plane.origin()}).ok());
  EXPECT_EQ((*localizer)->AddGps({1.0, {91.0, 0.0, 0.0}}).code(),
            absl::StatusCode::kInvalidArgument);
  ASSERT_TRUE(testing::Feed(scene, localizer->get()).ok());
  auto result = (*localizer)->Finish();
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_TRUE(result->georeference.has_value()) << result->summary.georeference;
  const int expected = (static_cast<int>(scene.poses.size()) + 1) / 2;
  EXPECT_EQ(result->summary.gps_fixes, expected + 1);
  EXPECT_EQ(result->georeference->fixes, expected);
  EXPECT_NEAR(result->georeference->yaw_rad, 0.5, 1e-6);
  EXPECT_LT(result->georeference->rms_m, 1e-6);
  const Eigen::Vector3d tree(2.0, 1.0, 0.0);
  EXPECT_LT((result->georeference->ToMap(plane.ToGeodetic(enu_from_map * tree)) - tree).norm(),
            1e-4);
  EXPECT_NE(result->summary.georeference.find("GPS georeference"), std::string::npos);
}

// The antenna 0.4 m ahead of and 1.1 m above the body origin: with the lever arm the fit is
// exact, without it the map is off by the arm.
TEST(SessionLocalizerTest, GpsLeverArmIsApplied) {
  testing::SceneOptions so;
  so.duration_s = 14.0;
  const SyntheticScene scene = MakeScene(so);
  const geometry::LocalTangentPlane plane({40.157, -76.307, 110.0});
  const Eigen::Vector3d lever(0.4, 0.0, 1.1);
  auto fit = [&](bool with_lever) -> std::optional<geometry::Georeference> {
    auto localizer = SessionLocalizer::Create(MaskOptions());
    EXPECT_TRUE(localizer.ok());
    for (const fusion::PoseSample& p : scene.poses) {
      fusion::GpsSample g{p.stamp_s, plane.ToGeodetic(p.map_from_body * lever)};
      if (with_lever) g.antenna_in_body = lever;
      EXPECT_TRUE((*localizer)->AddGps(g).ok());
    }
    EXPECT_TRUE(testing::Feed(scene, localizer->get()).ok());
    auto result = (*localizer)->Finish();
    EXPECT_TRUE(result.ok());
    return result.ok() ? result->georeference : std::nullopt;
  };
  const std::optional<geometry::Georeference> with = fit(true), without = fit(false);
  ASSERT_TRUE(with && without);
  const Eigen::Vector3d tree(2.0, 1.0, 0.0);
  const geometry::Geodetic where = plane.ToGeodetic(tree);  // enu_from_map = identity
  EXPECT_LT((with->ToMap(where) - tree).norm(), 1e-4);
  EXPECT_NEAR((without->ToMap(where) - tree).norm(), lever.norm(), 0.05);
}

TEST(SessionLocalizerTest, WithoutGpsTheSummarySaysSo) {
  const SyntheticScene scene = MakeScene();
  auto localizer = SessionLocalizer::Create(MaskOptions());
  ASSERT_TRUE(localizer.ok());
  ASSERT_TRUE(testing::Feed(scene, localizer->get()).ok());
  auto result = (*localizer)->Finish();
  ASSERT_TRUE(result.ok());
  EXPECT_FALSE(result->georeference.has_value());
  EXPECT_EQ(result->summary.georeference, "no GPS fixes");
}

TEST(OptionsTableTest, AppliesDottedAndNestedKeys) {
  LocalizeOptions o;
  nlohmann::json params = {{"fusion.depth_gating", false}, {"reid", {{"min_iou", 0.4}}}};
  ASSERT_TRUE(ApplyOptionsJson(params, &o).ok());
  EXPECT_FALSE(o.fusion.depth_gating);
  EXPECT_DOUBLE_EQ(o.reid.min_iou, 0.4);
  const nlohmann::json back = OptionsToJson(o);
  EXPECT_EQ(back["fusion.depth_gating"], false);
  EXPECT_EQ(back["reid.min_iou"], 0.4);
  EXPECT_EQ(back["fusion.window_s"], 1.5);
  EXPECT_EQ(back["tracking.min_iou"], 0.2);
  EXPECT_EQ(back["count.min_consecutive_frames"], 2);  // ours; METHOD.md: 3
  EXPECT_EQ(back["count.reference_rate_hz"], 5.0);
  EXPECT_EQ(back["pipeline.min_visible_fraction"], 0.3);
  EXPECT_EQ(back["pose_correction.prior_translation_m"], 0.006);
  EXPECT_EQ(back["pose_correction.trunks.enabled"], true);     // ours
  EXPECT_EQ(back["fragment_merge.max_session_mask_px"], 0.0);  // every session
  EXPECT_EQ(back["small_fruit.max_session_diameter_m"], 0.032);
  EXPECT_EQ(back["count.reference_speed_mps"], 1.0);
  EXPECT_EQ(back["small_fruit.min_visible_frames"], 3);
  EXPECT_EQ(back["pipeline.visible_disc_in_image"], false);  // ours, measured and left off
  EXPECT_EQ(back["tracking.max_centroid_distance_m"], 0.0);  // ours, measured and left off
  EXPECT_EQ(back["tracking.max_lateral_m"], 0.04);           // ours, the identity check
  EXPECT_EQ(back["pipeline.max_turn_rate_dps"], 0.0);        // ours, measured and left off
  EXPECT_EQ(back["fragment_merge.nearest_in_time"], false);  // ours, measured and left off
  EXPECT_EQ(back["fragment_merge.max_lateral_m"], 0.04);     // ours, the identity check
  EXPECT_EQ(back["fragment_merge.max_distance_m"], 0.20);
  EXPECT_EQ(back["fragment_merge.max_mask_px"], 0.0);  // any size, with the identity check
  EXPECT_EQ(back["reid.max_lateral_m"], 0.0);          // ours, measured and left off
  LocalizeOptions invalid;
  invalid.small_fruit.min_total_frames = -1;
  EXPECT_FALSE(invalid.Validate().ok());
  EXPECT_EQ(back["refinement.position_bound_m"], 0.05);
  EXPECT_EQ(back["reid.max_distance_m"], 0.30);
  EXPECT_EQ(back["reid.views_per_side"], kAutoReidViews);
  EXPECT_EQ(back["reid.prune_by_bounds"], true);
}

TEST(OptionsTableTest, OneSphereMergeFollowsTheBackendAndCameraRateUnlessSet) {
  LocalizeOptions o;
  EXPECT_EQ(OptionsToJson(o)["sphere_merge.one_sphere_reach_fraction"], kAutoOneSphereReach);
  o.segmentation.backend = "builtin";
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge(10.0).one_sphere_reach_fraction, 1.0);
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge(5.02).one_sphere_reach_fraction, 0.0);
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge().one_sphere_reach_fraction, 0.0);
  o.segmentation.backend = "masks";
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge(10.0).one_sphere_reach_fraction, 0.0);
  ASSERT_TRUE(ApplyOptionsJson({{"sphere_merge.one_sphere_reach_fraction", 0.8},
                                {"sphere_merge.one_sphere_max_rms_ratio", 1.5}},
                               &o)
                  .ok());
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge(5.0).one_sphere_reach_fraction, 0.8);
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge(5.0).one_sphere_max_rms_ratio, 1.5);
  EXPECT_EQ(ApplyOptionsJson({{"sphere_merge.one_sphere_min_inlier_fraction", 1.5}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(OptionsTableTest, SharedFrameMergeFollowsTheBackendUnlessSet) {
  LocalizeOptions o;
  EXPECT_EQ(OptionsToJson(o)["sphere_merge.max_shared_distance_fraction"], kAutoSharedDistance);
  o.segmentation.backend = "builtin";
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge().max_shared_distance_fraction, 0.6);
  o.segmentation.backend = "masks";
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge().max_shared_distance_fraction, 0.4);
  o.segmentation.backend = "onnx";
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge().max_shared_distance_fraction, 0.4);
  o.segmentation.backend = "masks";
  ASSERT_TRUE(ApplyOptionsJson({{"sphere_merge.max_shared_distance_fraction", 0.3},
                                {"segmentation.builtin.work_scale", 0.5}},
                               &o)
                  .ok());
  EXPECT_DOUBLE_EQ(o.EffectiveSphereMerge().max_shared_distance_fraction, 0.3);
  EXPECT_DOUBLE_EQ(o.segmentation.builtin.work_scale, 0.5);
  EXPECT_EQ(ApplyOptionsJson({{"sphere_merge.max_shared_distance_fraction", -0.5}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
  o.segmentation.backend = "builtin";
  EXPECT_EQ(ApplyOptionsJson({{"segmentation.builtin.morph_size", 4}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(OptionsTableTest, ReidViewsFollowTheBackendUnlessSet) {
  LocalizeOptions o;
  o.segmentation.backend = "masks";
  EXPECT_EQ(o.EffectiveReid().views_per_side, 3);
  o.segmentation.backend = "onnx";
  EXPECT_EQ(o.EffectiveReid().views_per_side, 3);
  o.segmentation.backend = "builtin";
  EXPECT_EQ(o.EffectiveReid().views_per_side, 2);
  ASSERT_TRUE(ApplyOptionsJson({{"reid.views_per_side", 4}}, &o).ok());
  EXPECT_EQ(o.EffectiveReid().views_per_side, 4);
  EXPECT_EQ(ApplyOptionsJson({{"reid.views_per_side", -1}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(OptionsTableTest, BuiltinShapeKeysAreSetAndValidated) {
  LocalizeOptions o;
  o.segmentation.backend = "builtin";
  ASSERT_TRUE(ApplyOptionsJson({{"segmentation.builtin.round_mean_hue_margin", -2},
                                {"segmentation.builtin.core_retry", false},
                                {"segmentation.builtin.fragment_max_radius_px", 0.0}},
                               &o)
                  .ok());
  EXPECT_EQ(o.segmentation.builtin.round_mean_hue_margin, -2);
  EXPECT_FALSE(o.segmentation.builtin.core_retry);
  EXPECT_DOUBLE_EQ(o.segmentation.builtin.fragment_max_radius_px, 0.0);
  const nlohmann::json back = OptionsToJson(o);
  EXPECT_EQ(back["segmentation.builtin.core_retry"], false);
  EXPECT_EQ(back["segmentation.builtin.round_mean_hue_margin"], -2);
  EXPECT_EQ(ApplyOptionsJson({{"segmentation.builtin.fragment_size_ratio", 0.5}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ApplyOptionsJson({{"segmentation.builtin.core_retry", 1.5}}, &o).code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(OptionsTableTest, UnknownKeysAndWrongTypesNameTheKey) {
  LocalizeOptions o;
  absl::Status s = ApplyOptionsJson({{"fusion.depth_gatin", true}}, &o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("fusion.depth_gatin"), std::string::npos);
  s = ApplyOptionsJson({{"tracking.min_iou", "high"}}, &o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(s.message()).find("tracking.min_iou"), std::string::npos);
  s = ApplyOptionsJson({{"count.min_consecutive_frames", 2.5}}, &o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  s = ApplyOptionsJson({{"tracking.min_iou", -1.0}}, &o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  s = ApplyOptionsJson(nlohmann::json::array(), &o);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace orchard::localize
