#include "fusion/lidar_odometry.h"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_perpendicular_plane.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace orchard::fusion {
namespace {

geometry::Pose Increment(const Eigen::Vector3d& velocity, const Eigen::Vector3d& angular_velocity,
                         double dt) {
  geometry::Pose step = geometry::Pose::Identity();
  const Eigen::Vector3d w = angular_velocity * dt;
  if (w.norm() > 0.0)
    step.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  step.translation() = velocity * dt;
  return step;
}

// Rotation taking the measured ground normal (body frame) to the map's up, without yaw.
Eigen::Matrix3d Levelling(const Eigen::Vector3d& up_in_body) {
  const Eigen::Matrix3d r =
      Eigen::Quaterniond::FromTwoVectors(up_in_body, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const double yaw = std::atan2(r(1, 0), r(0, 0));
  return Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix() * r;
}

}  // namespace

absl::Status LidarOdometryOptions::Validate() const {
  if (!registration.enabled) {
    return absl::InvalidArgumentError("lidar odometry needs its registration enabled");
  }
  ORCHARD_RETURN_IF_ERROR(registration.Validate());
  if (!(sample_step_s > 0.0 && sample_step_s <= 0.1)) {
    return absl::InvalidArgumentError("lidar odometry sample_step_s must be in (0, 0.1]");
  }
  if (!(ground_distance_m > 0.0)) {
    return absl::InvalidArgumentError("lidar odometry ground_distance_m must be > 0");
  }
  if (!(ground_max_tilt_rad > 0.0 && ground_max_tilt_rad < M_PI / 2)) {
    return absl::InvalidArgumentError("lidar odometry ground_max_tilt_rad must be in (0, pi/2)");
  }
  if (ground_min_inliers < 3) {
    return absl::InvalidArgumentError("lidar odometry ground_min_inliers must be >= 3");
  }
  if (!(gyro_prior_rotation_rad >= 0.0)) {
    return absl::InvalidArgumentError("lidar odometry gyro_prior_rotation_rad must be >= 0");
  }
  if (max_waiting_scans < 0) {
    return absl::InvalidArgumentError("lidar odometry max_waiting_scans must be >= 0");
  }
  if (!(max_velocity_gap_s > 0.0)) {
    return absl::InvalidArgumentError("lidar odometry max_velocity_gap_s must be > 0");
  }
  return absl::OkStatus();
}

LidarOdometry::LidarOdometry(LidarOdometryOptions options)
    : options_(std::move(options)), registration_(options_.registration) {}

geometry::Pose LidarOdometry::InitialPose(const LidarScan& scan,
                                          const geometry::Pose& body_from_lidar) {
  geometry::Pose pose = geometry::Pose::Identity();
  if (!options_.level_with_ground) return pose;
  const Eigen::Isometry3f b = body_from_lidar.cast<float>();
  const Eigen::Vector3f sensor = b.translation();
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  const float min_r2 =
      static_cast<float>(options_.registration.min_range_m * options_.registration.min_range_m);
  const float max_r2 =
      static_cast<float>(options_.registration.max_range_m * options_.registration.max_range_m);
  for (const Eigen::Vector3f& p : scan.points) {
    const float r2 = p.squaredNorm();
    if (r2 < min_r2 || r2 > max_r2) continue;
    const Eigen::Vector3f q = b * p;
    if (q.z() < sensor.z() - 0.3f) cloud->push_back(pcl::PointXYZ(q.x(), q.y(), q.z()));
  }
  if (static_cast<int>(cloud->size()) < options_.ground_min_inliers) return pose;
  pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>::Ptr model(
      new pcl::SampleConsensusModelPerpendicularPlane<pcl::PointXYZ>(cloud));
  model->setAxis(Eigen::Vector3f::UnitZ());
  model->setEpsAngle(options_.ground_max_tilt_rad);
  pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
  pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model);
  ransac.setDistanceThreshold(options_.ground_distance_m);
  ransac.setMaxIterations(500);
  if (!ransac.computeModel()) return pose;
  std::vector<int> inliers;
  ransac.getInliers(inliers);
  if (static_cast<int>(inliers.size()) < options_.ground_min_inliers) return pose;
  Eigen::VectorXf coefficients;
  model->optimizeModelCoefficients(inliers, ransac.model_coefficients_, coefficients);
  Eigen::Vector3d up = coefficients.head<3>().cast<double>().normalized();
  if (up.z() < 0.0) up = -up;
  pose.linear() = Levelling(up);
  stats_.ground_inliers = static_cast<int>(inliers.size());
  const Eigen::Matrix3d& r = pose.linear();
  stats_.level_roll_rad = std::atan2(r(2, 1), r(2, 2));
  stats_.level_pitch_rad = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  return pose;
}

Eigen::Vector3d LidarOdometry::RateOver(double t0, double t1, bool* from_gyro) const {
  *from_gyro = false;
  if (!options_.use_gyro || gyro_.empty() || gyro_.front().first > t0 || gyro_.back().first < t1) {
    return angular_velocity_;
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  const auto first = std::lower_bound(
      gyro_.begin(), gyro_.end(), t0,
      [](const std::pair<double, Eigen::Vector3d>& g, double t) { return g.first < t; });
  for (auto it = first; it != gyro_.end() && it->first <= t1; ++it) {
    sum += it->second;
    ++n;
  }
  *from_gyro = true;
  if (n > 0) return sum / n;
  // Sparser than the model's step: interpolate at the middle.
  const double mid = 0.5 * (t0 + t1);
  const auto after = std::lower_bound(
      gyro_.begin(), gyro_.end(), mid,
      [](const std::pair<double, Eigen::Vector3d>& g, double t) { return g.first < t; });
  if (after == gyro_.begin()) return after->second;
  const auto before = std::prev(after);
  const double span = after->first - before->first;
  const double w = span > 0.0 ? (mid - before->first) / span : 0.0;
  return (1.0 - w) * before->second + w * after->second;
}

absl::Status LidarOdometry::ExtendModel(double until_s, bool* all_gyro) {
  *all_gyro = true;
  while (model_.latest_stamp_s() < until_s) {
    const PoseSample& last = model_.samples().back();
    const double dt = std::min(options_.sample_step_s, until_s - last.stamp_s);
    const double t = dt < 1e-6 ? until_s : last.stamp_s + dt;
    bool from_gyro = false;
    const Eigen::Vector3d rate = RateOver(last.stamp_s, t, &from_gyro);
    *all_gyro = *all_gyro && from_gyro;
    ORCHARD_RETURN_IF_ERROR(
        model_.Add({t, last.map_from_body * Increment(velocity_, rate, t - last.stamp_s)}));
  }
  return absl::OkStatus();
}

std::vector<PoseSample> LidarOdometry::Emit(double until_s) {
  std::vector<PoseSample> out;
  for (const PoseSample& s : model_.samples()) {
    if (s.stamp_s <= emitted_until_s_ || s.stamp_s > until_s) continue;
    out.push_back({s.stamp_s, registration_.MapFromOdom(s.stamp_s) * s.map_from_body});
  }
  if (!out.empty()) emitted_until_s_ = out.back().stamp_s;
  return out;
}

absl::StatusOr<std::vector<PoseSample>> LidarOdometry::AddScan(
    const LidarScan& scan, const geometry::Pose& body_from_lidar) {
  ORCHARD_RETURN_IF_ERROR(options_.Validate());
  if (scan.points.empty()) {
    return absl::InvalidArgumentError(absl::StrCat("scan at ", scan.stamp_s, " has no points"));
  }
  float t_max = 0.0f;
  if (!scan.time_offset_s.empty()) {
    t_max = *std::max_element(scan.time_offset_s.begin(), scan.time_offset_s.end());
  }
  const double end_s = scan.stamp_s + t_max;
  if (end_s <= last_end_s_) {
    return absl::InvalidArgumentError(
        absl::StrCat("scan at ", scan.stamp_s, " is not after the previous one"));
  }
  last_end_s_ = end_s;
  waiting_.push_back({scan, body_from_lidar, end_s});
  return RegisterReady(false);
}

absl::StatusOr<std::vector<PoseSample>> LidarOdometry::AddGyro(
    double stamp_s, const Eigen::Vector3d& angular_velocity) {
  if (!std::isfinite(stamp_s) || !angular_velocity.allFinite()) {
    return absl::InvalidArgumentError(absl::StrCat("gyro sample at ", stamp_s, " is not finite"));
  }
  if (!gyro_.empty() && stamp_s <= gyro_.back().first) return std::vector<PoseSample>();
  gyro_.emplace_back(stamp_s, angular_velocity);
  ++stats_.gyro_samples;
  return RegisterReady(false);
}

absl::StatusOr<std::vector<PoseSample>> LidarOdometry::RegisterReady(bool all) {
  std::vector<PoseSample> out;
  while (!waiting_.empty()) {
    const Waiting& w = waiting_.front();
    const bool gyro_covers = !gyro_.empty() && gyro_.back().first >= w.end_s;
    const bool ready = all || !options_.use_gyro || stats_.gyro_samples == 0 || gyro_covers ||
                       static_cast<int>(waiting_.size()) > options_.max_waiting_scans;
    if (!ready) break;
    ORCHARD_RETURN_IF_ERROR(Register(w.scan, w.body_from_lidar));
    if (stats_.scans <= 2) ORCHARD_RETURN_IF_ERROR(Bootstrap(w));
    waiting_.pop_front();
    if (stats_.scans < 2) continue;  // the first scan is registered again with the velocity
    std::vector<PoseSample> poses = Emit(last_mid_s_);
    out.insert(out.end(), poses.begin(), poses.end());
    const double keep_from = emitted_until_s_ - 1.0;
    model_.DropBefore(keep_from);
    registration_.DropCorrectionsBefore(keep_from);
    while (gyro_.size() > 1 && gyro_[1].first < keep_from) gyro_.pop_front();
  }
  return out;
}

// The first scan was deskewed with no motion (its map smeared by a step of the walk): once the
// second gives the velocity, both are registered again from scratch with it.
absl::Status LidarOdometry::Bootstrap(const Waiting& scan) {
  if (stats_.scans == 1) {
    first_scan_ = scan;
    return absl::OkStatus();
  }
  // Everything but the velocity (and the gyro samples) starts again.
  registration_ = PoseCorrector(options_.registration);
  model_ = Trajectory();
  has_last_ = false;
  last_mid_s_ = -1e300;
  const int64_t gyro_samples = stats_.gyro_samples;
  stats_ = Stats();
  stats_.gyro_samples = gyro_samples;
  ORCHARD_RETURN_IF_ERROR(Register(first_scan_->scan, first_scan_->body_from_lidar));
  first_scan_.reset();
  return Register(scan.scan, scan.body_from_lidar);
}

absl::Status LidarOdometry::Register(const LidarScan& scan, const geometry::Pose& body_from_lidar) {
  float t_min = 0.0f;
  float t_max = 0.0f;
  if (!scan.time_offset_s.empty()) {
    const auto [lo, hi] = std::minmax_element(scan.time_offset_s.begin(), scan.time_offset_s.end());
    t_min = *lo;
    t_max = *hi;
  }
  const double start_s = scan.stamp_s + t_min;
  const double end_s = scan.stamp_s + t_max;
  if (model_.empty()) {
    ORCHARD_RETURN_IF_ERROR(model_.Add({start_s, InitialPose(scan, body_from_lidar)}));
  } else if (start_s - model_.latest_stamp_s() > options_.max_velocity_gap_s) {
    velocity_.setZero();  // a gap in the LiDAR: the motion before it says little
    angular_velocity_.setZero();
  }
  bool all_gyro = false;
  ORCHARD_RETURN_IF_ERROR(ExtendModel(std::max(end_s, start_s + 1e-3), &all_gyro));
  if (all_gyro) ++stats_.scans_with_gyro;
  registration_.SetPrior(options_.registration.prior_translation_m,
                         all_gyro && options_.gyro_prior_rotation_rad > 0.0
                             ? options_.gyro_prior_rotation_rad
                             : options_.registration.prior_rotation_rad);
  ORCHARD_ASSIGN_OR_RETURN(const PoseCorrector::ScanResult result,
                           registration_.AddScan(scan, model_, body_from_lidar));
  ORCHARD_ASSIGN_OR_RETURN(const geometry::Pose pose,
                           registration_.Corrected(model_, result.stamp_s));
  if (has_last_) {
    const double dt = result.stamp_s - last_mid_s_;
    const geometry::Pose delta = last_pose_.inverse() * pose;
    stats_.distance_m += delta.translation().norm();
    if (dt <= options_.max_velocity_gap_s) {
      velocity_ = delta.translation() / dt;
      const Eigen::AngleAxisd turn(delta.linear());
      angular_velocity_ = turn.axis() * turn.angle() / dt;
    } else {
      velocity_.setZero();
      angular_velocity_.setZero();
    }
  }
  has_last_ = true;
  last_mid_s_ = result.stamp_s;
  last_pose_ = pose;
  ++stats_.scans;
  return absl::OkStatus();
}

absl::StatusOr<std::vector<PoseSample>> LidarOdometry::Finish() {
  ORCHARD_ASSIGN_OR_RETURN(std::vector<PoseSample> out, RegisterReady(true));
  std::vector<PoseSample> rest = Emit(model_.latest_stamp_s());
  out.insert(out.end(), rest.begin(), rest.end());
  return out;
}

LidarOdometry::Stats LidarOdometry::stats() const {
  Stats s = stats_;
  s.registration = registration_.stats();
  return s;
}

}  // namespace orchard::fusion
