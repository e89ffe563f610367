// Copyright 2024 Orchard4D authors.
//
// The sensor streams the session pipeline reads from a bag, the message types
// it accepts for each, and where the sensor profile names its topic. The
// inspector (bag_assessment.h) and the streaming frame source both use this
// one table, so they agree on what a bag must hold.

#ifndef ORCHARD_SERVER_BAG_PIPELINE_INPUT_H_
#define ORCHARD_SERVER_BAG_PIPELINE_INPUT_H_

#include <string>
#include <string_view>
#include <vector>

#include "server/bag/sensor_profile.h"

namespace orchard::bag {

enum class PipelineInput {
  kLidarPoints,    // sensor_msgs/PointCloud2 scans
  kLidarPackets,   // raw Ouster lidar packets (need the metadata to decode)
  kLidarMetadata,  // Ouster sensor metadata JSON as std_msgs/String
  kImage,          // camera images
  kCameraInfo,     // camera intrinsics
  kOdometry,       // poses
  kImu,            // sensor_msgs/Imu
  kImuPackets,     // raw Ouster IMU packets
  kGps,            // sensor_msgs/NavSatFix
  kMasks,          // fruit masks (INTERFACES/simulator convention)
  kTfStatic,       // static transforms (LiDAR-camera extrinsic)
};

// How the inspector may look for a stream whose profile topic is absent.
enum class TopicDiscovery {
  kNone,    // only the profile topic
  kByName,  // a topic with the profile topic's last name component
  kByType,  // a unique topic of an accepted type, else kByName among them
};

struct PipelineInputSpec {
  PipelineInput input;
  const char* name;           // stable identifier used in JSON: "lidar_points"
  const char* description;    // for people: "LiDAR point clouds"
  const char* profile_field;  // the SensorProfile member: "points_topic"
  std::vector<std::string> accepted_types;
  std::string SensorProfile::*topic;  // where the profile names the topic
  TopicDiscovery discovery;
  // Plausible message rate; outside it the inspector warns. 0: unchecked.
  double min_rate_hz;
  double max_rate_hz;

  bool Accepts(std::string_view datatype) const;
  // "sensor_msgs/Image or sensor_msgs/CompressedImage".
  std::string AcceptedTypesText() const;
};

// All inputs, in the order the inspector resolves and reports them.
const std::vector<PipelineInputSpec>& PipelineInputSpecs();
const PipelineInputSpec& SpecFor(PipelineInput input);

// Raw Ouster lidar packets are turned into scans and raw IMU packets (LEGACY
// profile) into IMU samples (fusion/ouster_packets.h).

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_PIPELINE_INPUT_H_
