// Copyright 2024 Orchard4D authors.
//
// Motion messages: nav_msgs/Odometry -> fusion::PoseSample, sensor_msgs/Imu
// -> ImuSample, sensor_msgs/NavSatFix -> GpsFix (frame_source.h).

#ifndef ORCHARD_SERVER_BAG_NAVIGATION_MESSAGES_H_
#define ORCHARD_SERVER_BAG_NAVIGATION_MESSAGES_H_

#include <nav_msgs/Odometry.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>

#include "absl/status/statusor.h"
#include "fusion/sensor_data.h"
#include "server/bag/frame_source.h"

namespace orchard::bag {

// map_from_body from pose.pose (quaternion normalised). DataLoss for a
// non-finite position or a zero / non-finite quaternion.
absl::StatusOr<fusion::PoseSample> PoseFromOdometry(const nav_msgs::Odometry& odometry);

// DataLoss for non-finite rates or accelerations.
absl::StatusOr<ImuSample> ImuFromMessage(const sensor_msgs::Imu& imu);

// NotFound when the receiver has no fix (status < 0) or the position is not
// finite (the caller skips those).
absl::StatusOr<GpsFix> GpsFromMessage(const sensor_msgs::NavSatFix& fix);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_NAVIGATION_MESSAGES_H_
