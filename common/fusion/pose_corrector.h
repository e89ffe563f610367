#pragma once

// LiDAR pose correction of a drifting odometry: each scan, deskewed with the odometry, is
// registered against a persistent local map of the scans before it (scan-to-map, point-to-
// distribution ICP on a voxel map of Gaussians: planes such as the ground constrain their
// normal, lines such as trunks, posts and wires the two directions across them), then added to
// the map. The result is a slowly varying correction map_from_odom(t) that keeps a return pass
// registered to the map built on the first pass. Eigen only.

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/sensor_data.h"
#include "fusion/trajectory.h"
#include "fusion/trunk_landmarks.h"
#include "geometry/pose.h"

namespace orchard::fusion {

struct PoseCorrectorOptions {
  // Off: no registration; Corrected() is the odometry.
  bool enabled = true;
  // Scan points farther than max_range_m or nearer than min_range_m (the rig, the person) from
  // the sensor are not used.
  double min_range_m = 0.5;
  double max_range_m = 15.0;
  // The deskewed scan is downsampled to one point (centroid) per voxel of this size; those
  // points are added to the map.
  double scan_voxel_m = 0.10;
  // At most this many of them (spread evenly) take part in the registration.
  int max_registration_points = 2000;
  // Of them, the ground (within ground_band_m above the scan's 5th percentile of height) takes
  // at most this share when the rest has enough points.
  double max_ground_share = 0.25;
  double ground_band_m = 0.15;
  // Map voxel: each holds the mean and covariance of the scan points added in it (a Gaussian).
  // Coarser than the scan voxel so that a voxel's points describe a surface (ground, a trunk).
  double map_voxel_m = 0.12;
  // A map voxel is used once it holds this many points.
  int min_voxel_points = 4;
  // Shape of a voxel's points from the spreads (std) s0 <= s1 <= s2 along their principal
  // axes: a line when s1 < shape_ratio * s2 (vertical: a trunk or post, constrains both
  // directions across it; horizontal: a wire or a LiDAR ring on the ground, constrains only
  // the direction across it nearest to up), else a plane when s0 < shape_ratio * s1
  // (constrains its normal), else a blob (leaves; no constraint). A direction's residual is
  // scaled by the spread along it, at least min_std_m.
  double shape_ratio = 0.3;
  // 1: planes only; 2: no vertical lines (experiments, and the test where the trunk
  // landmarks alone hold the pose; 0 is the model above).
  int model = 0;
  double min_std_m = 0.01;
  // Correspondences: a point whose map voxel mean is farther than this is an outlier.
  double max_correspondence_m = 0.5;
  // Geman-McClure kernel on the Mahalanobis distance (in units of sigma).
  double kernel_sigma = 3.0;
  // Gauss-Newton iterations; stops when the update is below both thresholds.
  int max_iterations = 20;
  double convergence_translation_m = 1e-4;
  double convergence_rotation_rad = 1e-5;
  // A registration needs this many correspondences (else the previous correction is kept).
  int min_correspondences = 200;
  // A registration moving the pose by more than this from its initial guess is rejected.
  double max_step_translation_m = 0.3;
  double max_step_rotation_rad = 0.05;
  // Map voxels farther than map_keep_radius_m (horizontally) from the current pose are dropped
  // every prune_every_scans scans (a row of up to 60 m and its two sides stay).
  double map_keep_radius_m = 80.0;
  int prune_every_scans = 50;
  // Odometry prior (ours): each scan's registration step from the odometry-predicted pose is
  // penalised with these standard deviations per scan (0: no prior). Odometry drifts little
  // between two scans, so the prior holds the along-row direction, which trunks and posts
  // constrain only weakly, where a biased registration would otherwise walk off along a long
  // row; a return pass that disagrees with the map still pulls the correction over a few scans.
  double prior_translation_m = 0.0;
  double prior_rotation_rad = 0.0;
  // (experiment) While the odometry's heading differs by more than turn_min_yaw_rad from
  // turn_window_s before (a row end and the seconds after it), the rotation prior is this
  // instead (0: off).
  double turn_prior_rotation_rad = 0.0;
  double turn_window_s = 8.0;
  double turn_min_yaw_rad = 0.5;
  // Deskew: one pose per step of point time.
  double deskew_step_s = 0.001;
  // (ours) Stem centres as landmarks (trunk_landmarks.h): each matched centre of the scan is
  // pulled onto its landmark in the registration, which ties the passes on the two sides of a
  // row together across it. Off by default in the struct; the localizer turns it on.
  TrunkLandmarkOptions trunks = [] {
    TrunkLandmarkOptions t;
    t.enabled = false;
    return t;
  }();

  absl::Status Validate() const;
};

class PoseCorrector {
 public:
  struct Stats {
    int64_t scans = 0;                    // AddScan calls that produced a correction
    int64_t registrations = 0;            // against a non-empty map
    int64_t registrations_converged = 0;  // converged within max_iterations
    int64_t registrations_rejected = 0;   // too few correspondences or too large a step
    double mean_fitness = 0.0;            // mean share of registration points with a match
    double mean_iterations = 0.0;
    double max_correction_m = 0.0;        // largest |translation of map_from_odom|
    double max_correction_yaw_rad = 0.0;  // largest |yaw of map_from_odom|
    double max_step_m = 0.0;              // largest registration step (from its initial guess)
    double total_ms = 0.0;                // wall time in AddScan
    size_t map_voxels = 0;
    int64_t trunk_observations = 0;  // stems found in the scans
    int64_t trunk_matches = 0;       // of them, matched to a landmark in the registration
    size_t trunk_landmarks = 0;
  };

  // One registration (one scan), for diagnostics.
  struct ScanResult {
    double stamp_s = 0.0;  // mid time of the scan: where the correction is recorded
    geometry::Pose map_from_odom = geometry::Pose::Identity();
    int points = 0;           // registration points
    int correspondences = 0;  // in the last iteration
    int iterations = 0;
    bool converged = false;
    bool rejected = false;
    double step_m = 0.0;  // translation of the registration step
    int trunks = 0;       // stems found in the scan
    int trunk_matches = 0;
    double ms = 0.0;
  };

  // Options must be valid (AddScan returns Validate()'s error otherwise).
  explicit PoseCorrector(PoseCorrectorOptions options = {});

  // `scan` in the lidar frame with per-point times; `odometry` (map_from_body, drifting) must
  // cover the whole scan. Deskews with the odometry, registers against the map (initial guess:
  // the latest correction applied to the odometry), adds the registered scan to the map and
  // records map_from_odom = corrected * odometry^-1 at the scan's mid time. Scans must come in
  // time order. Errors as PointWindow::AddScan: Unavailable when the odometry does not reach
  // the scan's end yet (call again later), OutOfRange when the scan starts before it (skip);
  // InvalidArgument for invalid options or mismatched time offsets.
  absl::StatusOr<ScanResult> AddScan(const LidarScan& scan, const Trajectory& odometry,
                                     const geometry::Pose& body_from_lidar);

  // map_from_odom at t: interpolated between the recorded corrections, clamped at the ends;
  // identity before the first one or when disabled.
  geometry::Pose MapFromOdom(double t) const;
  // Corrected map_from_body at t: MapFromOdom(t) * odometry.At(t) (OutOfRange where the
  // odometry does not cover t).
  absl::StatusOr<geometry::Pose> Corrected(const Trajectory& odometry, double t) const;
  // Corrected poses at the odometry samples up to latest_corrected_s() (all of them when
  // disabled), what the pipeline uses instead of the raw odometry.
  Trajectory CorrectedTrajectory(const Trajectory& odometry) const;
  // Streaming form: appends to `out` the corrected odometry samples newer than out's latest
  // sample, up to latest_corrected_s() (when disabled, up to the odometry's latest sample).
  absl::Status AppendCorrected(const Trajectory& odometry, Trajectory* out) const;

  // Mid time of the latest registered scan (0 before the first).
  double latest_corrected_s() const { return latest_corrected_s_; }
  // The recorded corrections (stamp, map_from_odom).
  const Trajectory& corrections() const { return corrections_; }
  // Frees corrections no longer needed to interpolate at times >= time_s.
  void DropCorrectionsBefore(double time_s) { corrections_.DropBefore(time_s); }

  const Stats& stats() const { return stats_; }
  // The odometry prior of the next AddScans (options' prior_translation_m, prior_rotation_rad):
  // the LiDAR odometry holds the rotation where the gyro predicted it.
  void SetPrior(double translation_m, double rotation_rad) {
    options_.prior_translation_m = translation_m;
    options_.prior_rotation_rad = rotation_rad;
  }
  // Means of the map voxels with at least min_voxel_points points (map frame), for checks.
  std::vector<Eigen::Vector3f> MapPoints() const;

  // The scan of the latest AddScan, deskewed and corrected (map frame, scan_voxel_m
  // downsampled), for callers that want it without deskewing again.
  const std::vector<Eigen::Vector3f>& last_scan_points() const { return last_scan_; }

 private:
  enum class Shape : uint8_t { kNone, kPlane, kVerticalLine, kHorizontalLine };
  struct Voxel {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();  // sum of p p^T, relative to `origin`
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // first point (numerical stability)
    int count = 0;
    // Cached from the sums when count reaches cached_count.
    int cached_count = 0;
    Eigen::Vector3f mean = Eigen::Vector3f::Zero();
    Eigen::Matrix3f information = Eigen::Matrix3f::Zero();  // sum of n n^T / sigma^2
    Shape shape = Shape::kNone;
  };

  uint64_t MapKey(const Eigen::Vector3f& p) const;
  void AddToMap(const std::vector<Eigen::Vector3f>& points);
  void UpdateCache(Voxel* voxel) const;
  void Prune(const Eigen::Vector3d& center);

  PoseCorrectorOptions options_;
  float inv_map_voxel_;
  absl::flat_hash_map<uint64_t, Voxel> map_;
  Trajectory corrections_;
  double latest_corrected_s_ = 0.0;
  Stats stats_;
  std::vector<Eigen::Vector3f> last_scan_;
  TrunkLandmarks landmarks_;
};

}  // namespace orchard::fusion
