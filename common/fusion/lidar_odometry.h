#pragma once

// The built-in LiDAR odometry (METHOD.md section A: poses when a bag has no odometry topic).
// A constant-velocity motion model predicts each scan's poses, turning with the gyro when IMU
// samples are given (a person turning round at a row end turns faster than one scan's
// registration can follow from a constant rate); the scan, deskewed with that prediction, is
// registered against a local map of the scans before it (the scan-to-map
// registration of pose_corrector.h), and the velocity is re-estimated from the registered
// poses. The first scan fixes the frame: its origin is the body at the first scan, with yaw 0
// and roll and pitch levelled on the ground plane (a gravity-aligned frame, like a
// LiDAR-inertial odometry's). Eigen and PCL (the ground plane's RANSAC) only.

#include <Eigen/Core>
#include <cstdint>
#include <deque>
#include <optional>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/pose_corrector.h"
#include "fusion/sensor_data.h"
#include "fusion/trajectory.h"
#include "geometry/pose.h"

namespace orchard::fusion {

struct LidarOdometryOptions {
  // The scan-to-map registration: no translation prior (the constant-velocity prediction is
  // no odometry), a local map (a row's passes are tied together by the localizer's own pose
  // correction afterwards), a wider kernel and more iterations than the pose correction's, for
  // the prediction's larger errors.
  PoseCorrectorOptions registration = [] {
    PoseCorrectorOptions r;
    r.prior_translation_m = 0.0;
    r.prior_rotation_rad = 0.0;
    r.map_keep_radius_m = 30.0;
    // Finer than the pose correction's 0.10 m: one scan then fills map voxels with enough
    // points to register the next against (no odometry carries the first scans). 0.06 suits the
    // rig's 128 beams (tuning row 404 2.9 % mean count error against 3.9 %, held-out row 505
    // the same, the rig-rate row 401 0.45 against 0.53 x real time), but a 32-beam LiDAR (the
    // unit test's) then slides 4 m along a row.
    r.scan_voxel_m = 0.04;
    r.min_voxel_points = 3;
    r.min_correspondences = 50;
    r.max_iterations = 50;
    r.kernel_sigma = 6.0;
    r.max_step_translation_m = 0.5;
    r.max_step_rotation_rad = 0.2;
    return r;
  }();
  // The motion model's pose samples, this far apart.
  double sample_step_s = 0.01;
  // Roll and pitch of the first body pose from the first scan's ground plane (RANSAC on points
  // below the sensor whose plane is within ground_max_tilt_rad of the body's horizontal);
  // false: the first body pose is the identity.
  bool level_with_ground = true;
  double ground_distance_m = 0.05;
  double ground_max_tilt_rad = 0.35;
  int ground_min_inliers = 200;
  // The body's velocity is re-estimated from the registered poses of scans at most this far
  // apart (further: a gap in the LiDAR; the velocity is kept).
  double max_velocity_gap_s = 0.5;
  // Turn the prediction with the gyro (AddGyro) where its samples cover the scan; scans wait
  // for them, at most max_waiting_scans scans (then the constant rate is used).
  bool use_gyro = true;
  int max_waiting_scans = 3;
  // The rotation prior (per scan, rad) of a scan whose turn the gyro predicted; the
  // registration's own prior_rotation_rad otherwise. With a map of only a few scans the
  // registration's rotation is the weaker guess: without this prior the second scan of the unit
  // test's walk turned the whole map by 0.7 deg.
  double gyro_prior_rotation_rad = 0.002;

  absl::Status Validate() const;
};

class LidarOdometry {
 public:
  struct Stats {
    int64_t scans = 0;
    double level_roll_rad = 0.0;   // of the first body pose
    double level_pitch_rad = 0.0;  // of the first body pose
    int ground_inliers = 0;        // 0: not levelled
    int64_t gyro_samples = 0;
    int64_t scans_with_gyro = 0;  // predicted with the gyro over their whole span
    double distance_m = 0.0;      // path length of the registered poses
    PoseCorrector::Stats registration;
  };

  explicit LidarOdometry(LidarOdometryOptions options = {});

  // One scan (lidar frame, per-point times), in time order. Returns the poses (map_from_body)
  // that are final after it: the motion model's samples up to the mid time of the latest scan
  // registered (scans may wait for the gyro). InvalidArgument for invalid options, a scan
  // without points or one not after the previous.
  absl::StatusOr<std::vector<PoseSample>> AddScan(const LidarScan& scan,
                                                  const geometry::Pose& body_from_lidar);
  // One gyro sample: the body's angular velocity in the body frame (rad/s). Samples out of time
  // order are dropped. Returns the poses of the waiting scans it lets through.
  absl::StatusOr<std::vector<PoseSample>> AddGyro(double stamp_s,
                                                  const Eigen::Vector3d& angular_velocity);
  // After the last scan: the waiting scans, and the rest of the last one's poses, to its end.
  absl::StatusOr<std::vector<PoseSample>> Finish();

  Stats stats() const;
  const LidarOdometryOptions& options() const { return options_; }

 private:
  struct Waiting {
    LidarScan scan;
    geometry::Pose body_from_lidar;
    double end_s = 0.0;
  };
  absl::Status Register(const LidarScan& scan, const geometry::Pose& body_from_lidar);
  absl::Status Bootstrap(const Waiting& scan);
  absl::StatusOr<std::vector<PoseSample>> RegisterReady(bool all);
  geometry::Pose InitialPose(const LidarScan& scan, const geometry::Pose& body_from_lidar);
  absl::Status ExtendModel(double until_s, bool* all_gyro);
  // The turn over [t0, t1]: the gyro's mean rate when its samples cover the span, else the
  // constant rate.
  Eigen::Vector3d RateOver(double t0, double t1, bool* from_gyro) const;
  std::vector<PoseSample> Emit(double until_s);

  LidarOdometryOptions options_;
  PoseCorrector registration_;
  Trajectory model_;  // map_from_body predicted with constant velocity (the "odometry")
  Eigen::Vector3d velocity_ = Eigen::Vector3d::Zero();          // body frame, m/s
  Eigen::Vector3d angular_velocity_ = Eigen::Vector3d::Zero();  // body frame, rad/s
  bool has_last_ = false;
  double last_mid_s_ = -1e300;
  geometry::Pose last_pose_ = geometry::Pose::Identity();  // registered, at last_mid_s_
  double emitted_until_s_ = -1e300;
  double last_end_s_ = -1e300;  // of the latest scan given
  std::deque<Waiting> waiting_;
  std::optional<Waiting> first_scan_;                    // until the second scan gives the velocity
  std::deque<std::pair<double, Eigen::Vector3d>> gyro_;  // stamp, rate (body frame)
  Stats stats_;
};

}  // namespace orchard::fusion
