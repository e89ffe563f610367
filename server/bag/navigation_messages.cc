// Copyright 2024 Orchard4D authors.

#include "server/bag/navigation_messages.h"

#include <cmath>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "geometry/pose.h"

namespace orchard::bag {
namespace {

bool Finite(double a, double b, double c) {
  return std::isfinite(a) && std::isfinite(b) && std::isfinite(c);
}

std::optional<Eigen::Quaterniond> Rotation(const geometry_msgs::Quaternion& q) {
  const Eigen::Quaterniond rotation(q.w, q.x, q.y, q.z);
  const double norm = rotation.norm();
  if (!std::isfinite(norm) || norm < 1e-6) return std::nullopt;
  return rotation.normalized();
}

}  // namespace

absl::StatusOr<fusion::PoseSample> PoseFromOdometry(const nav_msgs::Odometry& odometry) {
  const geometry_msgs::Point& p = odometry.pose.pose.position;
  const std::optional<Eigen::Quaterniond> rotation = Rotation(odometry.pose.pose.orientation);
  if (!Finite(p.x, p.y, p.z) || !rotation) {
    return absl::DataLossError(
        "odometry pose has a non-finite position or a zero / non-finite quaternion");
  }
  fusion::PoseSample sample;
  sample.stamp_s = odometry.header.stamp.toSec();
  sample.map_from_body = geometry::MakePose(Eigen::Vector3d(p.x, p.y, p.z), *rotation);
  return sample;
}

absl::StatusOr<ImuSample> ImuFromMessage(const sensor_msgs::Imu& imu) {
  const auto& w = imu.angular_velocity;
  const auto& a = imu.linear_acceleration;
  if (!Finite(w.x, w.y, w.z) || !Finite(a.x, a.y, a.z)) {
    return absl::DataLossError("IMU sample has non-finite rates or accelerations");
  }
  ImuSample sample;
  sample.stamp_s = imu.header.stamp.toSec();
  sample.frame_id = imu.header.frame_id;
  if (!sample.frame_id.empty() && sample.frame_id.front() == '/') sample.frame_id.erase(0, 1);
  sample.angular_velocity = Eigen::Vector3d(w.x, w.y, w.z);
  sample.linear_acceleration = Eigen::Vector3d(a.x, a.y, a.z);
  if (imu.orientation_covariance[0] != -1.0) sample.orientation = Rotation(imu.orientation);
  return sample;
}

absl::StatusOr<GpsFix> GpsFromMessage(const sensor_msgs::NavSatFix& fix) {
  if (fix.status.status < sensor_msgs::NavSatStatus::STATUS_FIX) {
    return absl::NotFoundError("GPS receiver has no fix");
  }
  if (!Finite(fix.latitude, fix.longitude, fix.altitude)) {
    return absl::NotFoundError("GPS fix has a non-finite position");
  }
  if (std::abs(fix.latitude) > 90.0 || std::abs(fix.longitude) > 180.0) {
    return absl::NotFoundError(absl::StrCat("GPS fix has latitude ", fix.latitude, " / longitude ",
                                            fix.longitude, " outside [-90, 90] / [-180, 180]"));
  }
  GpsFix out;
  out.stamp_s = fix.header.stamp.toSec();
  out.frame_id = fix.header.frame_id;
  out.latitude_deg = fix.latitude;
  out.longitude_deg = fix.longitude;
  out.altitude_m = fix.altitude;
  for (size_t i = 0; i < 9; ++i) out.position_covariance[i] = fix.position_covariance[i];
  out.covariance_type = fix.position_covariance_type;
  out.status = fix.status.status;
  return out;
}

}  // namespace orchard::bag
