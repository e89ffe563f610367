#include "fusion/pose_corrector.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>
#include <vector>

#include "fusion/sensor_data.h"
#include "fusion/trajectory.h"
#include "geometry/pose.h"
#include "tests/unit/fusion/synthetic_walk.h"

namespace orchard::fusion {
namespace {

using synthetic_walk::kLane;
using synthetic_walk::kPi;
using synthetic_walk::kRowLength;
using synthetic_walk::kScanPeriod;
using synthetic_walk::kSpeed;
using synthetic_walk::MakeScan;
using synthetic_walk::Scene;
using synthetic_walk::TruthPose;
using synthetic_walk::WalkDuration;

// Odometry = drift(t) * truth(t): 1 % of the distance walked and 0.03 deg per metre of yaw.
geometry::Pose Drift(double t) {
  const double d = kSpeed * t;
  return geometry::MakePoseXyzRpy(0.01 * d * Eigen::Vector3d(0.8, 0.6, 0.05), 0.0, 0.0,
                                  0.03 * kPi / 180.0 * d);
}

geometry::Pose OdometryPose(double t) { return Drift(t) * TruthPose(t); }

using PoseFn = geometry::Pose (*)(double);

Trajectory MakeOdometry(double end, PoseFn odometry_pose = OdometryPose) {
  Trajectory odometry;
  for (double t = 0.0; t <= end + 1e-9; t += 0.01) {
    EXPECT_TRUE(odometry.Add({t, odometry_pose(t)}).ok());
  }
  return odometry;
}

struct WalkErrors {
  double max_corrected_m = 0.0;
  double max_corrected_rad = 0.0;
  double max_odometry_m = 0.0;
  int scans = 0;
};

// Also records the corrected position error of every scan (at its mid time) in `per_scan`.
WalkErrors Walk(PoseCorrector* corrector, double end, PoseFn odometry_pose = OdometryPose,
                std::vector<double>* per_scan = nullptr, Scene scene = Scene::kWalls) {
  const Trajectory odometry = MakeOdometry(end + 0.2, odometry_pose);
  WalkErrors errors;
  for (double start = 0.0; start + kScanPeriod <= end; start += kScanPeriod) {
    const LidarScan scan = MakeScan(start, scene);
    absl::StatusOr<PoseCorrector::ScanResult> result =
        corrector->AddScan(scan, odometry, geometry::Pose::Identity());
    EXPECT_TRUE(result.ok()) << result.status();
    ++errors.scans;
    const double t = start + 0.05;
    const absl::StatusOr<geometry::Pose> corrected = corrector->Corrected(odometry, t);
    EXPECT_TRUE(corrected.ok());
    const geometry::Pose truth = TruthPose(t);
    const double error_m = (corrected->translation() - truth.translation()).norm();
    if (per_scan != nullptr) per_scan->push_back(error_m);

    errors.max_corrected_m = std::max(errors.max_corrected_m, error_m);
    errors.max_corrected_rad =
        std::max(errors.max_corrected_rad,
                 Eigen::AngleAxisd(corrected->linear().transpose() * truth.linear()).angle());
    errors.max_odometry_m = std::max(errors.max_odometry_m,
                                     (odometry_pose(t).translation() - truth.translation()).norm());
  }
  return errors;
}

// The synthetic LiDAR is sparse (32 x 360): all its points take part.
PoseCorrectorOptions TestOptions() {
  PoseCorrectorOptions options;
  options.max_registration_points = 6000;
  return options;
}

TEST(PoseCorrectorTest, KeepsDriftingOdometryOnTheMap) {
  PoseCorrector corrector(TestOptions());
  const WalkErrors errors = Walk(&corrector, WalkDuration());
  EXPECT_GT(errors.max_odometry_m, 0.25);
  EXPECT_LT(errors.max_corrected_m, 0.03);
  EXPECT_LT(errors.max_corrected_rad, 0.5 * kPi / 180.0);  // odometry: 1 deg at the end
  const PoseCorrector::Stats& stats = corrector.stats();
  EXPECT_EQ(stats.scans, errors.scans);
  EXPECT_EQ(stats.registrations, errors.scans - 1);
  EXPECT_GT(stats.registrations_converged, stats.registrations * 9 / 10);
  // The first registrations may find too few map voxels with enough points.
  EXPECT_LE(stats.registrations_rejected, 3);
  std::printf("corrected max %.4f m %.4f deg, odometry max %.3f m, %.2f ms/scan\n",
              errors.max_corrected_m, errors.max_corrected_rad * 180 / kPi, errors.max_odometry_m,
              stats.total_ms / stats.scans);
  EXPECT_GT(stats.mean_fitness, 0.5);
  EXPECT_GT(stats.max_correction_m, 0.2);
  EXPECT_GT(stats.map_voxels, 1000u);

  // The corrected trajectory: odometry samples up to the latest corrected time.
  const Trajectory odometry = MakeOdometry(WalkDuration() + 0.2);
  const Trajectory corrected = corrector.CorrectedTrajectory(odometry);
  ASSERT_FALSE(corrected.empty());
  EXPECT_LE(corrected.latest_stamp_s(), corrector.latest_corrected_s());
  EXPECT_GT(corrected.latest_stamp_s(), corrector.latest_corrected_s() - 0.011);
  const double t = corrected.latest_stamp_s();
  EXPECT_LT((corrected.At(t)->translation() - TruthPose(t).translation()).norm(), 0.03);
  // Streaming form: the same samples.
  Trajectory streamed;
  ASSERT_TRUE(corrector.AppendCorrected(odometry, &streamed).ok());
  ASSERT_TRUE(corrector.AppendCorrected(odometry, &streamed).ok());
  EXPECT_EQ(streamed.size(), corrected.size());
}

TEST(PoseCorrectorTest, OdometryPriorLimitsTheStepPerScan) {
  // A prior of the pipeline's strength (6 mm / 0.1 mrad per scan; the rotation about twice this
  // walk's yaw drift of 0.03 deg/m) still follows the drift, and so does 2 mm.
  PoseCorrectorOptions options = TestOptions();
  options.prior_rotation_rad = 0.0001;
  for (double prior_translation_m : {0.006, 0.002}) {
    options.prior_translation_m = prior_translation_m;
    PoseCorrector with_prior(options);
    const WalkErrors errors = Walk(&with_prior, WalkDuration());
    EXPECT_LT(errors.max_corrected_m, 0.05) << prior_translation_m;
    EXPECT_GT(with_prior.stats().max_correction_m, 0.15) << prior_translation_m;
  }
  // A prior far tighter than the drift holds the correction near the odometry.
  options.prior_translation_m = 1e-5;
  options.prior_rotation_rad = 1e-6;
  PoseCorrector held(options);
  const WalkErrors held_errors = Walk(&held, WalkDuration());
  EXPECT_LT(held.stats().max_step_m, 0.001);
  EXPECT_LT(held.stats().max_correction_m, 0.05);
  EXPECT_GT(held_errors.max_corrected_m, 0.2);
}

// The drifting odometry with a sideways slip of kSlipM at the start of the return pass
// (ramped over 0.2 s), as the offset that shows when a walk comes round a row end.
constexpr double kSlipM = 0.12;
double SlipTime() { return (kRowLength + kPi * kLane) / kSpeed + 0.5; }
geometry::Pose SlippingOdometryPose(double t) {
  const double ramp = std::clamp((t - SlipTime()) / 0.2, 0.0, 1.0);
  geometry::Pose slip = geometry::Pose::Identity();
  slip.translation() = Eigen::Vector3d(0.6, 0.8, 0.0) * (kSlipM * ramp);
  return slip * OdometryPose(t);
}

TEST(PoseCorrectorTest, PipelinePriorCatchesUpWithASlipWithinSeconds) {
  // The localizer's prior (6 mm / 0.1 mrad per scan) against the 2 mm it replaced, with 500
  // registration points (in an orchard most of the 2000 lie on leaves, which constrain
  // nothing): after the slip, 6 mm takes the map's offset up within a few scans; 2 mm lags for
  // over ten seconds, while the scans it adds to the map draw a second copy of the row.
  auto catch_up = [](double prior_translation_m) {
    PoseCorrectorOptions options;
    options.max_registration_points = 500;
    options.prior_translation_m = prior_translation_m;
    options.prior_rotation_rad = 0.0001;
    PoseCorrector corrector(options);
    std::vector<double> errors;
    Walk(&corrector, WalkDuration(), SlippingOdometryPose, &errors);
    const size_t slip_scan = static_cast<size_t>(SlipTime() / kScanPeriod);
    // Scans after the slip until the error stays below 2 cm to the end of the walk.
    size_t settled = errors.size();
    for (size_t i = errors.size(); i-- > slip_scan;) {
      if (errors[i] > 0.02) break;
      settled = i;
    }
    double worst_after_3s = 0.0;
    for (size_t i = slip_scan + 30; i < errors.size(); ++i) {
      worst_after_3s = std::max(worst_after_3s, errors[i]);
    }
    std::printf("prior %.3f m: settled %zu scans after the slip, worst from 3 s on %.4f m\n",
                prior_translation_m, settled - slip_scan, worst_after_3s);
    return std::pair<size_t, double>(settled - slip_scan, worst_after_3s);
  };
  const auto [fast_scans, fast_worst] = catch_up(0.006);
  EXPECT_LE(fast_scans, 10u);
  EXPECT_LT(fast_worst, 0.025);
  const auto [slow_scans, slow_worst] = catch_up(0.002);
  EXPECT_GT(slow_scans, 50u);
  EXPECT_GT(slow_worst, 0.05);
}

TEST(PoseCorrectorTest, TrunkCentresAloneHoldTheWalkOnTheMap) {
  // Only trunks and the ground. With the landmarks on, the scan points near a stem leave the
  // surface registration, and model 2 drops the map's vertical lines as well: only the trunk
  // centres fix the pose across and along the row, through the slip at the start of the
  // return pass, which sees the other half of each trunk. With the centres' weight taken away
  // (a 10 m sigma) nothing does. The synthetic LiDAR is sparse: a taller slice, fewer points.
  auto worst_after_slip = [](double sigma_m) {
    PoseCorrectorOptions options = TestOptions();
    options.model = 2;
    options.trunks.enabled = true;
    options.trunks.min_sigma_m = sigma_m;
    options.trunks.slice_min_m = 0.1;
    options.trunks.slice_max_m = 0.9;
    options.trunks.min_points = 8;
    PoseCorrector corrector(options);
    std::vector<double> errors;
    Walk(&corrector, WalkDuration(), SlippingOdometryPose, &errors, Scene::kRowOnly);
    const size_t from = static_cast<size_t>(SlipTime() / kScanPeriod) + 30;
    double worst = 0.0;
    for (size_t i = from; i < errors.size(); ++i) worst = std::max(worst, errors[i]);
    const PoseCorrector::Stats& stats = corrector.stats();
    std::printf(
        "sigma %.2f m: worst error from 3 s after the slip %.4f m; stems %lld, matched "
        "%lld, landmarks %zu\n",
        sigma_m, worst, static_cast<long long>(stats.trunk_observations),
        static_cast<long long>(stats.trunk_matches), stats.trunk_landmarks);
    EXPECT_GT(stats.trunk_observations, 5 * stats.scans);
    EXPECT_GT(stats.trunk_matches, stats.trunk_observations * 9 / 10);
    return std::pair<double, size_t>(worst, stats.trunk_landmarks);
  };
  const auto [held, landmarks] = worst_after_slip(0.01);
  EXPECT_LT(held, 0.03);
  EXPECT_EQ(landmarks, 13u);  // one per trunk
  const auto [loose, unused] = worst_after_slip(10.0);
  EXPECT_GT(loose, 0.08);
}

TEST(PoseCorrectorTest, TurnPriorLoosensTheRotationOnlyAroundTurns) {
  // A rotation prior that holds the heading (1 urad per scan) except where the odometry has
  // turned by more than turn_min_yaw_rad within turn_window_s: the heading drift (0.03 deg/m)
  // is left on the first straight and taken out at the row end.
  PoseCorrectorOptions options = TestOptions();
  options.prior_translation_m = 0.006;
  options.prior_rotation_rad = 1e-6;
  options.turn_prior_rotation_rad = 0.001;
  PoseCorrector corrector(options);
  Walk(&corrector, WalkDuration());
  const double turn_start_s = kRowLength / kSpeed;
  const double turn_end_s = (kRowLength + kPi * kLane) / kSpeed;
  double max_yaw_straight = 0.0;
  double max_yaw_after = 0.0;
  for (const PoseSample& s : corrector.corrections().samples()) {
    const double yaw =
        std::abs(std::atan2(s.map_from_body.linear()(1, 0), s.map_from_body.linear()(0, 0)));
    if (s.stamp_s < turn_start_s - 0.5) max_yaw_straight = std::max(max_yaw_straight, yaw);
    if (s.stamp_s > turn_end_s) max_yaw_after = std::max(max_yaw_after, yaw);
  }
  std::printf("correction yaw: first straight max %.5f rad, after the turn max %.5f rad\n",
              max_yaw_straight, max_yaw_after);
  EXPECT_LT(max_yaw_straight, 5e-4);
  EXPECT_GT(max_yaw_after, 5e-3);
  // Without the turn prior the heading stays held.
  options.turn_prior_rotation_rad = 0.0;
  PoseCorrector held(options);
  Walk(&held, WalkDuration());
  EXPECT_LT(held.stats().max_correction_yaw_rad, 2e-3);
}

TEST(PoseCorrectorTest, DisabledIsOdometry) {
  PoseCorrectorOptions options;
  options.enabled = false;
  PoseCorrector corrector(options);
  const double end = 3.0;
  const Trajectory odometry = MakeOdometry(end + 0.2);
  for (double start = 0.0; start + kScanPeriod <= end; start += kScanPeriod) {
    ASSERT_TRUE(corrector.AddScan(MakeScan(start), odometry, geometry::Pose::Identity()).ok());
  }
  EXPECT_EQ(corrector.stats().registrations, 0);
  for (double t : {0.0, 1.0, 2.95, 3.1}) {
    const absl::StatusOr<geometry::Pose> pose = corrector.Corrected(odometry, t);
    ASSERT_TRUE(pose.ok());
    EXPECT_TRUE(pose->isApprox(OdometryPose(t), 1e-12));
  }
  const Trajectory corrected = corrector.CorrectedTrajectory(odometry);
  EXPECT_EQ(corrected.size(), odometry.size());
}

TEST(PoseCorrectorTest, IdentityBeforeTheFirstScanAndWithoutDrift) {
  PoseCorrector corrector(TestOptions());
  const Trajectory odometry = MakeOdometry(1.0);
  EXPECT_TRUE(corrector.MapFromOdom(0.5).isApprox(geometry::Pose::Identity()));
  // Truth as odometry: the corrections stay near identity.
  Trajectory truth;
  for (double t = 0.0; t <= 2.2; t += 0.01) ASSERT_TRUE(truth.Add({t, TruthPose(t)}).ok());
  for (double start = 0.0; start + kScanPeriod <= 2.0; start += kScanPeriod) {
    ASSERT_TRUE(corrector.AddScan(MakeScan(start), truth, geometry::Pose::Identity()).ok());
  }
  EXPECT_LT(corrector.stats().max_correction_m, 0.01);
}

TEST(PoseCorrectorTest, ReportsCoverageAndBadInput) {
  PoseCorrector corrector;
  const Trajectory odometry = MakeOdometry(1.0);
  LidarScan scan = MakeScan(0.95);
  EXPECT_TRUE(
      absl::IsUnavailable(corrector.AddScan(scan, odometry, geometry::Pose::Identity()).status()));
  Trajectory late;
  ASSERT_TRUE(late.Add({0.5, geometry::Pose::Identity()}).ok());
  ASSERT_TRUE(late.Add({2.0, geometry::Pose::Identity()}).ok());
  EXPECT_TRUE(absl::IsOutOfRange(
      corrector.AddScan(MakeScan(0.0), late, geometry::Pose::Identity()).status()));
  scan = MakeScan(0.0);
  scan.time_offset_s.pop_back();
  EXPECT_TRUE(absl::IsInvalidArgument(
      corrector.AddScan(scan, odometry, geometry::Pose::Identity()).status()));
  ASSERT_TRUE(corrector.AddScan(MakeScan(0.2), odometry, geometry::Pose::Identity()).ok());
  // Not after the previous scan.
  EXPECT_TRUE(absl::IsInvalidArgument(
      corrector.AddScan(MakeScan(0.1), odometry, geometry::Pose::Identity()).status()));
}

TEST(PoseCorrectorOptionsTest, Validate) {
  EXPECT_TRUE(PoseCorrectorOptions().Validate().ok());
  PoseCorrectorOptions options;
  options.map_voxel_m = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.shape_ratio = 1.5;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.min_range_m = 20.0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.max_iterations = 0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.prior_translation_m = -0.001;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.turn_prior_rotation_rad = -0.001;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.turn_window_s = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.model = 3;
  EXPECT_FALSE(options.Validate().ok());
  options = {};
  options.trunks.max_radius_m = 0.0;
  const absl::Status trunks = options.Validate();
  EXPECT_FALSE(trunks.ok());
  EXPECT_NE(trunks.message().find("trunks.max_radius_m"), std::string::npos) << trunks;
  options = {};
  options.max_iterations = 0;
  PoseCorrector corrector(options);
  EXPECT_TRUE(absl::IsInvalidArgument(
      corrector.AddScan(MakeScan(0.0), MakeOdometry(1.0), geometry::Pose::Identity()).status()));
}

}  // namespace
}  // namespace orchard::fusion
