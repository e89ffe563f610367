#pragma once

#include <cstdint>
#include <string>

namespace orchard::integration {

// A small, valid session bag in the rig's layout: /ouster/points
// (sensor_msgs/PointCloud2), /spinnaker/image_raw (sensor_msgs/Image),
// /spinnaker/camera_info (sensor_msgs/CameraInfo), /Odometry (nav_msgs/Odometry).
struct TestBagOptions {
  double duration_s = 1.0;
  double lidar_hz = 10.0;
  double camera_hz = 10.0;
  double odometry_hz = 20.0;
  int points_per_scan = 1024;
  int image_width = 64;
  int image_height = 48;
  // Varies the point and pixel contents, so bags of different seeds differ.
  uint32_t seed = 1;
  // Bad-input variants: drop a stream, or write images in another encoding.
  bool odometry = true;
  bool tf_static = true;  // body -> camera and body -> os_sensor (the rig's extrinsic)
  std::string image_encoding = "rgb8";
  // Non-empty: the LiDAR as raw Ouster packets (ouster_ros/PacketMsg on /ouster/lidar_packets)
  // with this text on /ouster/metadata, instead of /ouster/points. The packets are those of
  // kTestOusterMetadata's sensor.
  std::string ouster_metadata;
};

// A 4-beam, 16-column Ouster at 10 Hz (RNG15_RFL8_NIR8, 4 columns a packet).
extern const char* const kTestOusterMetadata;

// The number of topics WriteTestBag writes (with the default options).
inline constexpr int kTestBagTopics = 5;

// Writes the bag; returns its size in bytes (throws on failure).
int64_t WriteTestBag(const std::string& path, const TestBagOptions& options = {});

// Options for a bag of at least `min_bytes` (grows the point clouds).
TestBagOptions OptionsForSize(int64_t min_bytes, uint32_t seed);

// `size` bytes of deterministic noise that is not a bag.
void WriteGarbageFile(const std::string& path, int64_t size, uint32_t seed);

// The first `keep_fraction` of `source`'s bytes (a bag cut off mid-transfer).
void WriteTruncatedCopy(const std::string& source, const std::string& path, double keep_fraction);

}  // namespace orchard::integration
