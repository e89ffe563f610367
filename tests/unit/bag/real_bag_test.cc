// Copyright 2024 Orchard4D authors.
//
// The real Ouster bag in ../shared/data/ouster: raw packets and metadata of an
// OS-0-128 (one 512-column scan), recorded by ouster_ros under /os_node0.

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <set>
#include <string>

#include "fusion/ouster_packets.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/bag_assessment.h"
#include "server/bag/bag_summary.h"
#include "server/bag/ouster_messages.h"

namespace orchard::bag {
namespace {

using ::testing::AllOf;
using ::testing::Contains;
using ::testing::DoubleNear;
using ::testing::HasSubstr;

const std::string& RealBagPath() {
  static const std::string* const kPath =
      new std::string(std::string(ORCHARD_SHARED_DIR) + "/data/ouster/512x10_raw.bag");
  return *kPath;
}

class RealOusterBagTest : public ::testing::Test {
 protected:
  void SetUp() override {
    // The real data lives in ../shared beside the checkout (CI has it too).
    ASSERT_TRUE(std::filesystem::exists(RealBagPath()))
        << RealBagPath() << " is not there (ORCHARD_SHARED_DIR)";
  }
};

TEST_F(RealOusterBagTest, TopicsTypesAndCounts) {
  absl::StatusOr<BagSummary> summary = InspectBag(RealBagPath(), SensorProfile::OrchardRig());
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_EQ(summary->version, "2.0");
  EXPECT_EQ(summary->size_bytes, 289543u);
  ASSERT_EQ(summary->topics.size(), 3u);
  EXPECT_EQ(summary->message_count, 43u);

  const TopicSummary* lidar = summary->FindTopic("/os_node0/lidar_packets");
  ASSERT_NE(lidar, nullptr);
  EXPECT_EQ(lidar->datatype, "ouster_ros/PacketMsg");
  EXPECT_EQ(lidar->message_count, 32u);  // one 512-column scan, 16 per packet
  EXPECT_THAT(lidar->rate_hz, DoubleNear(321.2, 0.5));

  const TopicSummary* imu = summary->FindTopic("/os_node0/imu_packets");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->datatype, "ouster_ros/PacketMsg");
  EXPECT_EQ(imu->message_count, 10u);
  EXPECT_THAT(imu->rate_hz, DoubleNear(100.0, 0.1));

  const TopicSummary* metadata = summary->FindTopic("/os_node0/metadata");
  ASSERT_NE(metadata, nullptr);
  EXPECT_EQ(metadata->datatype, "std_msgs/String");
  EXPECT_EQ(metadata->message_count, 1u);

  EXPECT_EQ(summary->start_time_ns, 1723828414279578824);
  EXPECT_EQ(summary->end_time_ns, 1723828414376097122);
  EXPECT_THAT(summary->duration_s(), DoubleNear(0.0965183, 1e-6));
}

TEST_F(RealOusterBagTest, PacketsAreALidarSourceButTheBagLacksImagesAndPoses) {
  absl::StatusOr<BagSummary> summary = InspectBag(RealBagPath(), SensorProfile::OrchardRig());
  ASSERT_TRUE(summary.ok()) << summary.status();
  const BagAssessment a = Assess(*summary, SensorProfile::OrchardRig());

  EXPECT_EQ(a.lidar_source, "ouster_packets");
  EXPECT_EQ(a.TopicFor(PipelineInput::kLidarPackets), "/os_node0/lidar_packets");
  EXPECT_EQ(a.TopicFor(PipelineInput::kLidarMetadata), "/os_node0/metadata");
  EXPECT_EQ(a.TopicFor(PipelineInput::kImuPackets), "/os_node0/imu_packets");
  EXPECT_TRUE(a.Input(PipelineInput::kLidarPackets).substituted);
  EXPECT_THAT(a.warnings, ::testing::Not(Contains(HasSubstr("not decoded"))));
  EXPECT_THAT(a.warnings, ::testing::Not(Contains(HasSubstr("no IMU"))));
  EXPECT_THAT(a.warnings, ::testing::Not(Contains(HasSubstr("LiDAR only"))));
  EXPECT_THAT(a.ignored_topics, ::testing::IsEmpty());

  EXPECT_FALSE(a.processable);
  ASSERT_EQ(a.errors.size(), 2u);
  EXPECT_THAT(a.errors[0],
              AllOf(HasSubstr("/spinnaker/image_raw"), HasSubstr("sensor_msgs/Image")));
  EXPECT_THAT(a.errors[1], AllOf(HasSubstr("/Odometry"), HasSubstr("nav_msgs/Odometry")));
}

// The real IMU packets: 48 bytes each, their gyro clock stepping by 10 ms (100 Hz), the sensor
// nearly still and level on the rig (the accelerometer reads 1 g up, the gyro under 6 deg/s),
// and the
// metadata's IMU placement (identity rotation, a few mm off the sensor origin).
TEST_F(RealOusterBagTest, ImuPacketsDecode) {
  rosbag::Bag bag(RealBagPath(), rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m :
       rosbag::View(bag, rosbag::TopicQuery("/os_node0/metadata"))) {
    absl::StatusOr<fusion::OusterSensorInfo> info =
        fusion::ParseOusterMetadata(m.instantiate<std_msgs::String>()->data);
    ASSERT_TRUE(info.ok()) << info.status();
    EXPECT_EQ(info->imu_profile, "LEGACY");
    const Eigen::Matrix3d rotation = info->imu_to_sensor_mm.topLeftCorner<3, 3>();
    const double offset_mm = info->imu_to_sensor_mm.topRightCorner<3, 1>().norm();
    EXPECT_TRUE(rotation.isIdentity(1e-9));
    EXPECT_GT(offset_mm, 1.0);
    EXPECT_LT(offset_mm, 30.0);
  }
  std::vector<fusion::OusterImuPacket> packets;
  for (const rosbag::MessageInstance& m :
       rosbag::View(bag, rosbag::TopicQuery("/os_node0/imu_packets"))) {
    const boost::shared_ptr<ouster_ros::PacketMsg> message = m.instantiate<ouster_ros::PacketMsg>();
    ASSERT_NE(message, nullptr);
    absl::StatusOr<fusion::OusterImuPacket> p =
        fusion::DecodeOusterImuPacket(message->buf.data(), message->buf.size());
    ASSERT_TRUE(p.ok()) << p.status();
    packets.push_back(*p);
  }
  ASSERT_EQ(packets.size(), 10u);
  std::vector<double> steps_ms;
  for (size_t i = 0; i < packets.size(); ++i) {
    const fusion::OusterImuPacket& p = packets[i];
    // Up is the sensor's z; the readings run 2-5 % over 1 g (9.97-10.34 m/s^2 here).
    EXPECT_NEAR(p.acceleration_mps2.norm(), 9.81, 0.8) << i;
    EXPECT_GT(p.acceleration_mps2.z(), 0.99 * p.acceleration_mps2.norm()) << i;
    EXPECT_LT(p.angular_velocity_rps.norm(), 0.1) << i;
    if (i > 0) steps_ms.push_back((p.gyro_ns - packets[i - 1].gyro_ns) * 1e-6);
  }
  std::sort(steps_ms.begin(), steps_ms.end());
  EXPECT_NEAR(steps_ms[steps_ms.size() / 2], 10.0, 0.5);
}

// The real packets through the decoder: every packet is the metadata's size, the 32 packets are
// one rotation of 512 columns, column clocks step by a 5120th of a second, and neighbouring pixels
// of a real scene lie at similar ranges (a decoder reading the wrong bytes gives noise).
TEST_F(RealOusterBagTest, PacketsDecodeIntoOneRotation) {
  rosbag::Bag bag(RealBagPath(), rosbag::bagmode::Read);
  std::optional<fusion::OusterSensorInfo> info;
  for (const rosbag::MessageInstance& m :
       rosbag::View(bag, rosbag::TopicQuery("/os_node0/metadata"))) {
    absl::StatusOr<fusion::OusterSensorInfo> parsed =
        fusion::ParseOusterMetadata(m.instantiate<std_msgs::String>()->data);
    ASSERT_TRUE(parsed.ok()) << parsed.status();
    info = *parsed;
  }
  ASSERT_TRUE(info.has_value());
  EXPECT_EQ(info->columns_per_frame, 512);
  EXPECT_EQ(info->pixels_per_column, 128);

  fusion::OusterScanBuilder builder(*info);
  std::vector<fusion::OusterColumn> columns;
  std::vector<fusion::LidarScan> scans;
  std::set<int> frame_ids;
  for (const rosbag::MessageInstance& m :
       rosbag::View(bag, rosbag::TopicQuery("/os_node0/lidar_packets"))) {
    const boost::shared_ptr<ouster_ros::PacketMsg> message = m.instantiate<ouster_ros::PacketMsg>();
    ASSERT_NE(message, nullptr);
    const std::vector<uint8_t>& buf = message->buf;
    absl::StatusOr<fusion::OusterPacket> packet =
        fusion::DecodeOusterPacket(*info, buf.data(), buf.size());
    ASSERT_TRUE(packet.ok()) << packet.status();
    frame_ids.insert(packet->frame_id);
    for (fusion::OusterColumn& c : packet->columns) columns.push_back(std::move(c));
    absl::StatusOr<std::optional<fusion::LidarScan>> done =
        builder.Add(buf.data(), buf.size(), m.getTime().toSec());
    ASSERT_TRUE(done.ok()) << done.status();
    if (*done) scans.push_back(**std::move(done));
  }
  if (std::optional<fusion::LidarScan> last = builder.Flush()) scans.push_back(*std::move(last));
  EXPECT_EQ(builder.duplicate_columns(), 0u);
  ASSERT_EQ(columns.size(), 512u);
  std::set<int> ids;
  size_t valid = 0, returns = 0;
  for (const fusion::OusterColumn& c : columns) {
    ids.insert(c.measurement_id);
    valid += c.valid;
    for (uint32_t r : c.range_mm) returns += r > 0;
  }
  EXPECT_EQ(ids.size(), 512u);
  EXPECT_EQ(valid, 512u);
  EXPECT_EQ(frame_ids.size(), 1u);
  ASSERT_EQ(scans.size(), 1u);
  EXPECT_GT(returns, 512u * 128 / 5);  // 28751 of 65536 pixels have a return
  std::vector<double> steps;
  for (size_t i = 1; i < columns.size(); ++i) {
    if (columns[i].measurement_id == columns[i - 1].measurement_id + 1) {
      steps.push_back(1e-9 *
                      static_cast<double>(columns[i].timestamp_ns - columns[i - 1].timestamp_ns));
    }
  }
  ASSERT_FALSE(steps.empty());
  std::sort(steps.begin(), steps.end());
  EXPECT_NEAR(steps[steps.size() / 2], 1.0 / 5120, 1e-6);  // 512 columns at 10 Hz
  // Ranges of horizontally neighbouring pixels (same beam, next column) with returns.
  std::vector<double> jumps;
  for (size_t i = 1; i < columns.size(); ++i) {
    for (int p = 0; p < 128; ++p) {
      const double a = columns[i - 1].range_mm[p], b = columns[i].range_mm[p];
      if (a > 0 && b > 0) jumps.push_back(std::abs(a - b) / std::max(a, b));
    }
  }
  std::sort(jumps.begin(), jumps.end());
  EXPECT_LT(jumps[jumps.size() / 2], 0.02);  // 0.0043 on this scan
  size_t points = 0;
  for (const fusion::LidarScan& s : scans) points += s.points.size();
  EXPECT_EQ(points, returns);
  // The scan spans one rotation; an OS-0 sees 45 deg up and down.
  EXPECT_NEAR(scans[0].time_offset_s.back(), 511.0 / 5120, 2e-4);
  for (const Eigen::Vector3f& p : scans[0].points) {
    const double elevation = std::atan2(p.z() - 0.03618, std::hypot(p.x(), p.y())) * 180 / M_PI;
    if (p.norm() > 1.0f) {
      EXPECT_LT(std::abs(elevation), 46.5) << p.transpose();
    }
  }
}

}  // namespace
}  // namespace orchard::bag
