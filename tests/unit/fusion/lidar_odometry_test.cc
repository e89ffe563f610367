#include "fusion/lidar_odometry.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "fusion/sensor_data.h"
#include "fusion/trajectory.h"
#include "geometry/pose.h"
#include "tests/unit/fusion/synthetic_walk.h"

namespace orchard::fusion {
namespace {

using synthetic_walk::kPi;
using synthetic_walk::kScanPeriod;
using synthetic_walk::MakeScan;
using synthetic_walk::TruthPose;
using synthetic_walk::WalkDuration;

// The walk starts here, where the walker leans (roll 0.9 deg, pitch 0.8 deg).
constexpr double kStart = 0.3;

LidarOdometryOptions TestOptions() {
  LidarOdometryOptions options;
  options.registration.max_registration_points = 6000;  // the synthetic LiDAR is sparse
  return options;
}

struct WalkRun {
  Trajectory poses;
  double max_error_m = 0.0;
  double max_error_rad = 0.0;
  double max_height_error_m = 0.0;
  double end_s = 0.0;
};

// The body's angular velocity (body frame) at t, as a gyro measures it.
Eigen::Vector3d TrueRate(double t) {
  constexpr double kH = 1e-4;
  const Eigen::AngleAxisd turn(TruthPose(t - kH).linear().transpose() * TruthPose(t + kH).linear());
  return turn.axis() * turn.angle() / (2 * kH);
}

// Feeds the walk's scans from kStart to `end`, each after the gyro samples (200 Hz) of its span
// unless `gyro` is false; compares every emitted pose with the truth in the odometry's frame:
// the body at the first scan, gravity-aligned, yaw 0.
WalkRun Drive(LidarOdometry* odometry, double end, bool gyro = true) {
  WalkRun run;
  double next_gyro = kStart - 0.05;
  const geometry::Pose odom_from_world = geometry::GravityAligned(TruthPose(kStart)).inverse();
  std::vector<PoseSample> all;
  double start = kStart;
  for (; start + kScanPeriod <= end; start += kScanPeriod) {
    for (; gyro && next_gyro <= start + kScanPeriod + 0.005; next_gyro += 0.005) {
      absl::StatusOr<std::vector<PoseSample>> poses =
          odometry->AddGyro(next_gyro, TrueRate(next_gyro));
      EXPECT_TRUE(poses.ok()) << poses.status();
      if (poses.ok()) all.insert(all.end(), poses->begin(), poses->end());
    }
    absl::StatusOr<std::vector<PoseSample>> poses =
        odometry->AddScan(MakeScan(start), geometry::Pose::Identity());
    EXPECT_TRUE(poses.ok()) << poses.status();
    if (!poses.ok()) return run;
    all.insert(all.end(), poses->begin(), poses->end());
  }
  run.end_s = start;
  const absl::StatusOr<std::vector<PoseSample>> rest = odometry->Finish();
  EXPECT_TRUE(rest.ok()) << rest.status();
  if (rest.ok()) all.insert(all.end(), rest->begin(), rest->end());
  for (const PoseSample& s : all) {
    EXPECT_TRUE(run.poses.Add(s).ok());
    const geometry::Pose truth = odom_from_world * TruthPose(s.stamp_s);
    run.max_error_m =
        std::max(run.max_error_m, (s.map_from_body.translation() - truth.translation()).norm());
    run.max_height_error_m =
        std::max(run.max_height_error_m,
                 std::abs(s.map_from_body.translation().z() - truth.translation().z()));
    run.max_error_rad =
        std::max(run.max_error_rad,
                 Eigen::AngleAxisd(s.map_from_body.linear().transpose() * truth.linear()).angle());
  }
  return run;
}

TEST(LidarOdometryTest, FollowsTheWalkFromItsScansAndGyro) {
  LidarOdometry odometry(TestOptions());
  const WalkRun run = Drive(&odometry, WalkDuration());
  const LidarOdometry::Stats stats = odometry.stats();
  std::printf("with the gyro: max error %.4f m %.3f deg over %.1f m, %.2f ms/scan\n",
              run.max_error_m, run.max_error_rad * 180 / kPi, stats.distance_m,
              stats.registration.total_ms / stats.scans);
  // 33 m of walking round a row end (0.57 rad/s), with no odometry: 0.11 m at most at this
  // commit. Most of it is a yaw offset of 0.4 deg taken in the first scans, whose map is sparse
  // (one ring of this LiDAR per map voxel), and which the return pass takes back.
  EXPECT_GT(stats.distance_m, 30.0);
  EXPECT_LT(run.max_error_m, 0.2);
  EXPECT_LT(run.max_error_rad, 1.5 * kPi / 180.0);
  EXPECT_EQ(stats.scans, static_cast<int64_t>(std::round((run.end_s - kStart) / kScanPeriod)));
  EXPECT_EQ(stats.scans_with_gyro, stats.scans);
  EXPECT_LE(stats.registration.registrations_rejected, 3);
  // The poses cover the walk from its first scan to the end of its last, in time order.
  ASSERT_FALSE(run.poses.empty());
  EXPECT_NEAR(run.poses.first_stamp_s(), kStart, 1e-9);
  EXPECT_NEAR(run.poses.latest_stamp_s(), run.end_s, 2 * kScanPeriod / 360);
  for (size_t i = 1; i < run.poses.size(); ++i) {
    EXPECT_LE(run.poses.samples()[i].stamp_s - run.poses.samples()[i - 1].stamp_s,
              TestOptions().sample_step_s + 1e-9);
  }

  // Without the gyro the constant-rate prediction misses the turn's onset by 3 deg a scan,
  // beyond the registration's reach, and the walk is lost there.
  LidarOdometry blind(TestOptions());
  const WalkRun without = Drive(&blind, WalkDuration(), /*gyro=*/false);
  std::printf("without the gyro: max error %.4f m %.3f deg\n", without.max_error_m,
              without.max_error_rad * 180 / kPi);
  EXPECT_EQ(blind.stats().scans_with_gyro, 0);
  EXPECT_GT(without.max_error_m, 4 * run.max_error_m);
}

TEST(LidarOdometryTest, TheFirstPoseIsLevelledOnTheGround) {
  const geometry::Pose start = TruthPose(kStart);
  const Eigen::Vector3d rpy_truth(std::atan2(start.linear()(2, 1), start.linear()(2, 2)),
                                  std::asin(-start.linear()(2, 0)), 0.0);
  ASSERT_GT(std::abs(rpy_truth.x()), 0.01);  // the test needs a lean to find
  ASSERT_GT(std::abs(rpy_truth.y()), 0.01);

  // The ground of the first scan, which the walker's sway turns by 0.3 deg while it lasts.
  LidarOdometry levelled(TestOptions());
  ASSERT_TRUE(levelled.AddScan(MakeScan(kStart), geometry::Pose::Identity()).ok());
  EXPECT_GT(levelled.stats().ground_inliers, 200);
  EXPECT_NEAR(levelled.stats().level_roll_rad, rpy_truth.x(), 0.005);
  EXPECT_NEAR(levelled.stats().level_pitch_rad, rpy_truth.y(), 0.005);

  // Unlevelled, the map leans by the walker's first lean (0.9 and 0.8 deg), and the walk's
  // height drifts off with it.
  LidarOdometryOptions options = TestOptions();
  options.level_with_ground = false;
  LidarOdometry unlevelled(options);
  LidarOdometry levelled_again(TestOptions());
  const WalkRun flat = Drive(&levelled_again, kStart + 10.0);
  const WalkRun leaning = Drive(&unlevelled, kStart + 10.0);
  std::printf("height error over 10 m: levelled %.4f m, unlevelled %.4f m\n",
              flat.max_height_error_m, leaning.max_height_error_m);
  EXPECT_EQ(unlevelled.stats().ground_inliers, 0);
  EXPECT_LT(flat.max_height_error_m, 0.05);
  EXPECT_GT(leaning.max_height_error_m, 2 * flat.max_height_error_m);
}

TEST(LidarOdometryTest, ScansWaitForTheGyroThatCoversThem) {
  LidarOdometry odometry(TestOptions());
  auto gyro_until = [&](double from, double until) {
    std::vector<PoseSample> out;
    for (double t = from; t <= until + 1e-9; t += 0.005) {
      absl::StatusOr<std::vector<PoseSample>> poses = odometry.AddGyro(t, TrueRate(t));
      EXPECT_TRUE(poses.ok()) << poses.status();
      if (poses.ok()) out.insert(out.end(), poses->begin(), poses->end());
    }
    return out;
  };
  gyro_until(kStart - 0.05, kStart + 0.05);
  // The gyro reaches half way through the first scan: it waits.
  absl::StatusOr<std::vector<PoseSample>> poses =
      odometry.AddScan(MakeScan(kStart), geometry::Pose::Identity());
  ASSERT_TRUE(poses.ok()) << poses.status();
  EXPECT_TRUE(poses->empty());
  EXPECT_EQ(odometry.stats().scans, 0);
  // Covered, it is registered; its poses come once the second scan gives the walk's velocity.
  EXPECT_TRUE(gyro_until(kStart + 0.055, kStart + 0.105).empty());
  EXPECT_EQ(odometry.stats().scans, 1);
  poses = odometry.AddScan(MakeScan(kStart + kScanPeriod), geometry::Pose::Identity());
  ASSERT_TRUE(poses.ok()) << poses.status();
  EXPECT_TRUE(poses->empty());
  const std::vector<PoseSample> released = gyro_until(kStart + 0.11, kStart + 0.205);
  ASSERT_FALSE(released.empty());
  EXPECT_NEAR(released.front().stamp_s, kStart, 1e-9);
  EXPECT_EQ(odometry.stats().scans_with_gyro, 2);

  // When the gyro stops, at most max_waiting_scans scans wait; the next lets the oldest through.
  const int wait = TestOptions().max_waiting_scans;
  for (int k = 0; k < wait; ++k) {
    poses = odometry.AddScan(MakeScan(kStart + (2 + k) * kScanPeriod), geometry::Pose::Identity());
    ASSERT_TRUE(poses.ok()) << poses.status();
    EXPECT_TRUE(poses->empty()) << k;
  }
  poses = odometry.AddScan(MakeScan(kStart + (2 + wait) * kScanPeriod), geometry::Pose::Identity());
  ASSERT_TRUE(poses.ok()) << poses.status();
  EXPECT_FALSE(poses->empty());
  EXPECT_EQ(odometry.stats().scans, 3);
  // Finish registers the rest, without the gyro, and covers the last scan to its end.
  const absl::StatusOr<std::vector<PoseSample>> rest = odometry.Finish();
  ASSERT_TRUE(rest.ok()) << rest.status();
  EXPECT_EQ(odometry.stats().scans, 3 + wait);
  EXPECT_EQ(odometry.stats().scans_with_gyro, 2);
  ASSERT_FALSE(rest->empty());
  EXPECT_NEAR(rest->back().stamp_s, kStart + (3 + wait) * kScanPeriod, 2 * kScanPeriod / 360);
}

TEST(LidarOdometryTest, BadInputIsAnError) {
  LidarOdometry odometry(TestOptions());
  EXPECT_TRUE(absl::IsInvalidArgument(
      odometry.AddScan(LidarScan{1.0, {}, {}}, geometry::Pose::Identity()).status()));
  ASSERT_TRUE(odometry.AddScan(MakeScan(kStart), geometry::Pose::Identity()).ok());
  const absl::Status again =
      odometry.AddScan(MakeScan(kStart), geometry::Pose::Identity()).status();
  EXPECT_TRUE(absl::IsInvalidArgument(again)) << again;

  LidarOdometryOptions off = TestOptions();
  off.registration.enabled = false;
  EXPECT_FALSE(off.Validate().ok());
  LidarOdometry disabled(off);
  EXPECT_TRUE(absl::IsInvalidArgument(
      disabled.AddScan(MakeScan(kStart), geometry::Pose::Identity()).status()));
  EXPECT_TRUE(
      absl::IsInvalidArgument(odometry.AddGyro(std::nan(""), Eigen::Vector3d::Zero()).status()));
  LidarOdometryOptions bad = TestOptions();
  bad.sample_step_s = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = TestOptions();
  bad.ground_max_tilt_rad = 2.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = TestOptions();
  bad.max_waiting_scans = -1;
  EXPECT_FALSE(bad.Validate().ok());
  bad = TestOptions();
  bad.gyro_prior_rotation_rad = -0.1;
  EXPECT_FALSE(bad.Validate().ok());
  EXPECT_TRUE(TestOptions().Validate().ok());
}

}  // namespace
}  // namespace orchard::fusion
