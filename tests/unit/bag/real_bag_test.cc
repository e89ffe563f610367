// Copyright 2024 Orchard4D authors.
//
// The real Ouster bag in ../shared/data/ouster: raw packets and metadata of an
// OS-0-128 (one 512-column scan), recorded by ouster_ros under /os_node0.

#include <filesystem>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/bag_assessment.h"
#include "server/bag/bag_summary.h"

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
  EXPECT_THAT(a.warnings, Contains(HasSubstr("decoder is not available yet")));
  EXPECT_THAT(a.ignored_topics, ::testing::IsEmpty());

  EXPECT_FALSE(a.processable);
  ASSERT_EQ(a.errors.size(), 2u);
  EXPECT_THAT(a.errors[0],
              AllOf(HasSubstr("/spinnaker/image_raw"), HasSubstr("sensor_msgs/Image")));
  EXPECT_THAT(a.errors[1], AllOf(HasSubstr("/Odometry"), HasSubstr("nav_msgs/Odometry")));
}

}  // namespace
}  // namespace orchard::bag
