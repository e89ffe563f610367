// Copyright 2024 Orchard4D authors.
//
// Writes small ROS1 bags for the tests: each stream a topic, a message kind,
// a count and a rate, with real (Debian ROS1) message types.

#ifndef ORCHARD_TESTS_UNIT_BAG_TEST_BAG_WRITER_H_
#define ORCHARD_TESTS_UNIT_BAG_TEST_BAG_WRITER_H_

#include <cstdint>
#include <string>
#include <vector>

namespace orchard::bag::testing {

enum class MessageKind {
  kPointCloud2,
  kImage,
  kCompressedImage,
  kCameraInfo,
  kOdometry,
  kImu,
  kNavSatFix,
  kTfStatic,
  kString,
};

struct TestStream {
  std::string topic;
  MessageKind kind;
  int count = 10;
  double rate_hz = 10.0;
  double start_offset_s = 0.0;  // after kTestBagStartSec
};

enum class TestCompression { kNone, kLz4, kBz2 };

inline constexpr uint32_t kTestBagStartSec = 1718000000;

// Messages are interleaved in time order; PointCloud2 carries
// `cloud_points` xyz points so bags can be made large.
void WriteTestBag(const std::string& path, const std::vector<TestStream>& streams,
                  TestCompression compression = TestCompression::kNone, int cloud_points = 64);

// A bag the pipeline can process: points, images, camera info, odometry,
// IMU, GPS, masks and static transforms, 2 s at the rig's rates.
std::vector<TestStream> CompleteRigStreams();

// A fresh path in a per-process directory under the test temp dir (removed
// at exit), e.g. ".../orchard_bag_test_123/12_name.bag".
std::string TempPath(const std::string& name);

std::string ReadFile(const std::string& path);
void WriteFile(const std::string& path, const std::string& bytes);

}  // namespace orchard::bag::testing

#endif  // ORCHARD_TESTS_UNIT_BAG_TEST_BAG_WRITER_H_
