// Copyright 2024 Orchard4D authors.

#include "server/bag/sensor_profile.h"

#include <cctype>
#include <map>
#include <utility>

#include "absl/strings/str_cat.h"

namespace orchard::bag {

bool IsValidTopicName(const std::string& topic) {
  if (topic.size() < 2 || topic.front() != '/' || topic.back() == '/') {
    return false;
  }
  char previous = '\0';
  for (char c : topic) {
    const bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/';
    if (!ok) return false;
    if (c == '/' && previous == '/') return false;
    // A name component must not start with a digit.
    if (previous == '/' && std::isdigit(static_cast<unsigned char>(c))) {
      return false;
    }
    previous = c;
  }
  return true;
}

absl::Status SensorProfile::Validate() const {
  const std::pair<const char*, const std::string*> topics[] = {
      {"points_topic", &points_topic},
      {"image_topic", &image_topic},
      {"camera_info_topic", &camera_info_topic},
      {"imu_topic", &imu_topic},
      {"gps_topic", &gps_topic},
      {"odometry_topic", &odometry_topic},
      {"masks_topic", &masks_topic},
      {"tf_static_topic", &tf_static_topic},
      {"lidar_packets_topic", &lidar_packets_topic},
      {"lidar_metadata_topic", &lidar_metadata_topic},
      {"imu_packets_topic", &imu_packets_topic},
  };
  std::map<std::string, const char*> used_by;
  for (const auto& [field, topic] : topics) {
    if (topic->empty()) continue;
    if (!IsValidTopicName(*topic)) {
      return absl::InvalidArgumentError(
          absl::StrCat("sensor profile: ", field, " '", *topic,
                       "' is not a ROS topic name (expected e.g. /ouster/points)"));
    }
    auto [it, inserted] = used_by.emplace(*topic, field);
    if (!inserted) {
      return absl::InvalidArgumentError(
          absl::StrCat("sensor profile: ", field, " and ", it->second, " are both '", *topic, "'"));
    }
  }
  if (image_topic.empty()) {
    return absl::InvalidArgumentError("sensor profile: image_topic is required (camera images)");
  }
  if (odometry_topic.empty()) {
    return absl::InvalidArgumentError("sensor profile: odometry_topic is required (poses)");
  }
  if (points_topic.empty() && lidar_packets_topic.empty()) {
    return absl::InvalidArgumentError(
        "sensor profile: points_topic or lidar_packets_topic is required "
        "(a LiDAR source)");
  }
  for (const std::string& topic : excluded_topics) {
    if (!IsValidTopicName(topic)) {
      return absl::InvalidArgumentError(
          absl::StrCat("sensor profile: excluded topic '", topic, "' is not a ROS topic name"));
    }
  }
  return absl::OkStatus();
}

SensorProfile SensorProfile::OrchardRig() { return SensorProfile(); }

}  // namespace orchard::bag
