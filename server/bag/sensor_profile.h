// Copyright 2024 Orchard4D authors.
//
// SensorProfile: which bag topics hold which sensor streams. The built-in
// profile is the rig of the public 4D orchard dataset (Ouster OS0-128 +
// FLIR "spinnaker" camera + Faster-LIO odometry); a calibration file can
// override any topic (see sensor_profile_file.h).

#ifndef ORCHARD_SERVER_BAG_SENSOR_PROFILE_H_
#define ORCHARD_SERVER_BAG_SENSOR_PROFILE_H_

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace orchard::bag {

struct SensorProfile {
  // An empty topic disables that input (only allowed for optional inputs).
  std::string points_topic = "/ouster/points";                // PointCloud2
  std::string image_topic = "/spinnaker/image_raw";           // Image / Compressed
  std::string camera_info_topic = "/spinnaker/camera_info";   // CameraInfo
  std::string imu_topic = "/ouster/imu";                      // sensor_msgs/Imu
  std::string gps_topic = "/gps/fix";                         // NavSatFix
  std::string odometry_topic = "/Odometry";                   // nav_msgs/Odometry
  std::string masks_topic = "/fruit_masks";                   // Image / Compressed
  std::string tf_static_topic = "/tf_static";                 // tf2_msgs/TFMessage
  std::string lidar_packets_topic = "/ouster/lidar_packets";  // ouster_ros
  std::string lidar_metadata_topic = "/ouster/metadata";      // std_msgs/String
  std::string imu_packets_topic = "/ouster/imu_packets";      // ouster_ros

  // When a profile topic is absent (or has the wrong type), look for the
  // stream elsewhere in the bag: a unique topic of an accepted type, or one
  // with the same last name component (/os_node0/lidar_packets for
  // /ouster/lidar_packets). Every substitution is reported as a warning.
  bool discover_topics_by_type = true;
  // Topics never picked by discovery: derived outputs that look like sensor
  // streams (Faster-LIO's world-frame registered cloud is a PointCloud2).
  std::vector<std::string> excluded_topics = {"/cloud_registered", "/cloud_registered_body"};

  // Set by a calibration file that carries camera intrinsics / the
  // LiDAR-camera extrinsic, so a bag without /camera_info or /tf_static
  // can still be processed without a warning about it.
  bool camera_intrinsics_provided = false;
  bool extrinsic_provided = false;

  // Topic names are ROS graph names (/a/b_c); required inputs (image,
  // odometry, a LiDAR source) must not be disabled; no topic may serve two
  // inputs.
  absl::Status Validate() const;

  // The public 4D orchard dataset's rig (../shared/data/orchard-rig/rig.yaml).
  static SensorProfile OrchardRig();
};

// True for a valid absolute ROS graph resource name such as "/ouster/points".
bool IsValidTopicName(const std::string& topic);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_SENSOR_PROFILE_H_
