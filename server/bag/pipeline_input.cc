// Copyright 2024 Orchard4D authors.

#include "server/bag/pipeline_input.h"

#include <algorithm>
#include <cstdlib>

#include "absl/strings/str_join.h"

namespace orchard::bag {

bool PipelineInputSpec::Accepts(std::string_view datatype) const {
  return std::find(accepted_types.begin(), accepted_types.end(), datatype) != accepted_types.end();
}

std::string PipelineInputSpec::AcceptedTypesText() const {
  return absl::StrJoin(accepted_types, " or ");
}

const std::vector<PipelineInputSpec>& PipelineInputSpecs() {
  static const auto* const kSpecs = new std::vector<PipelineInputSpec>{
      {PipelineInput::kLidarPoints,
       "lidar_points",
       "LiDAR point clouds",
       "points_topic",
       {"sensor_msgs/PointCloud2"},
       &SensorProfile::points_topic,
       TopicDiscovery::kByType,
       5.0,
       25.0},
      {PipelineInput::kLidarPackets,
       "lidar_packets",
       "Ouster LiDAR packets",
       "lidar_packets_topic",
       {"ouster_ros/PacketMsg"},
       &SensorProfile::lidar_packets_topic,
       TopicDiscovery::kByType,
       50.0,
       5000.0},
      {PipelineInput::kLidarMetadata,
       "lidar_metadata",
       "Ouster sensor metadata",
       "lidar_metadata_topic",
       {"std_msgs/String"},
       &SensorProfile::lidar_metadata_topic,
       TopicDiscovery::kByName,
       0.0,
       0.0},
      {PipelineInput::kImage,
       "image",
       "camera images",
       "image_topic",
       {"sensor_msgs/Image", "sensor_msgs/CompressedImage"},
       &SensorProfile::image_topic,
       TopicDiscovery::kByType,
       1.0,
       60.0},
      {PipelineInput::kCameraInfo,
       "camera_info",
       "camera intrinsics",
       "camera_info_topic",
       {"sensor_msgs/CameraInfo"},
       &SensorProfile::camera_info_topic,
       TopicDiscovery::kByType,
       0.0,
       0.0},
      {PipelineInput::kOdometry,
       "odometry",
       "poses",
       "odometry_topic",
       {"nav_msgs/Odometry"},
       &SensorProfile::odometry_topic,
       TopicDiscovery::kByType,
       5.0,
       1000.0},
      {PipelineInput::kImu,
       "imu",
       "IMU",
       "imu_topic",
       {"sensor_msgs/Imu"},
       &SensorProfile::imu_topic,
       TopicDiscovery::kByType,
       20.0,
       2000.0},
      {PipelineInput::kImuPackets,
       "imu_packets",
       "Ouster IMU packets",
       "imu_packets_topic",
       {"ouster_ros/PacketMsg"},
       &SensorProfile::imu_packets_topic,
       TopicDiscovery::kByName,
       20.0,
       2000.0},
      {PipelineInput::kGps,
       "gps",
       "GPS fixes",
       "gps_topic",
       {"sensor_msgs/NavSatFix"},
       &SensorProfile::gps_topic,
       TopicDiscovery::kByType,
       0.2,
       100.0},
      {PipelineInput::kMasks,
       "masks",
       "fruit masks",
       "masks_topic",
       {"sensor_msgs/Image", "sensor_msgs/CompressedImage"},
       &SensorProfile::masks_topic,
       TopicDiscovery::kByName,
       0.5,
       60.0},
      {PipelineInput::kTfStatic,
       "tf_static",
       "static transforms",
       "tf_static_topic",
       {"tf2_msgs/TFMessage"},
       &SensorProfile::tf_static_topic,
       TopicDiscovery::kNone,
       0.0,
       0.0},
  };
  return *kSpecs;
}

const PipelineInputSpec& SpecFor(PipelineInput input) {
  for (const PipelineInputSpec& spec : PipelineInputSpecs()) {
    if (spec.input == input) return spec;
  }
  std::abort();  // Every enumerator has a row in the table.
}

}  // namespace orchard::bag
