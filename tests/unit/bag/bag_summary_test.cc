// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_summary.h"

#include <filesystem>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/bag_file_layout.h"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::CompleteRigStreams;
using ::orchard::bag::testing::kTestBagStartSec;
using ::orchard::bag::testing::MessageKind;
using ::orchard::bag::testing::TempPath;
using ::orchard::bag::testing::TestCompression;
using ::orchard::bag::testing::WriteTestBag;
using ::testing::DoubleNear;
using ::testing::HasSubstr;

constexpr int64_t kStartNs = int64_t{kTestBagStartSec} * 1000000000;

TEST(InspectBagTest, CountsTimesAndRatesComeFromTheIndex) {
  const std::string path = TempPath("complete.bag");
  WriteTestBag(path, CompleteRigStreams());

  absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
  ASSERT_TRUE(summary.ok()) << summary.status();

  EXPECT_EQ(summary->path, path);
  EXPECT_EQ(summary->version, "2.0");
  EXPECT_EQ(summary->size_bytes, std::filesystem::file_size(path));
  EXPECT_EQ(summary->topics.size(), 8u);
  EXPECT_EQ(summary->message_count, 20u * 5 + 200 + 2 + 1);
  EXPECT_EQ(summary->connection_count, 8u);
  EXPECT_GT(summary->chunk_count, 1u);
  EXPECT_EQ(summary->start_time_ns, kStartNs);
  EXPECT_EQ(summary->end_time_ns, kStartNs + 1990000000);  // last IMU sample
  EXPECT_THAT(summary->duration_s(), DoubleNear(1.99, 1e-9));

  const TopicSummary* points = summary->FindTopic("/ouster/points");
  ASSERT_NE(points, nullptr);
  EXPECT_EQ(points->datatype, "sensor_msgs/PointCloud2");
  EXPECT_EQ(points->message_count, 20u);
  EXPECT_EQ(points->connections, 1);
  EXPECT_EQ(points->first_time_ns, kStartNs);
  EXPECT_EQ(points->last_time_ns, kStartNs + 1900000000);
  EXPECT_THAT(points->rate_hz, DoubleNear(10.0, 1e-6));
  EXPECT_THAT(points->max_gap_s, DoubleNear(0.1, 1e-6));

  const TopicSummary* image = summary->FindTopic("/spinnaker/image_raw");
  ASSERT_NE(image, nullptr);
  EXPECT_EQ(image->datatype, "sensor_msgs/Image");
  EXPECT_EQ(image->first_time_ns, kStartNs + 20000000);

  const TopicSummary* imu = summary->FindTopic("/ouster/imu");
  ASSERT_NE(imu, nullptr);
  EXPECT_EQ(imu->message_count, 200u);
  EXPECT_THAT(imu->rate_hz, DoubleNear(100.0, 1e-6));

  const TopicSummary* tf = summary->FindTopic("/tf_static");
  ASSERT_NE(tf, nullptr);
  EXPECT_EQ(tf->datatype, "tf2_msgs/TFMessage");
  EXPECT_EQ(tf->message_count, 1u);
  EXPECT_EQ(tf->rate_hz, 0.0);

  ASSERT_EQ(summary->compression.size(), 1u);
  EXPECT_EQ(summary->compression[0].compression, "none");
  EXPECT_EQ(summary->compression[0].chunks, summary->chunk_count);

  // The topics are sorted by name.
  for (size_t i = 1; i < summary->topics.size(); ++i) {
    EXPECT_LT(summary->topics[i - 1].name, summary->topics[i].name);
  }
}

TEST(InspectBagTest, ReportsChunkCompression) {
  for (const auto& [compression, name] :
       {std::pair{TestCompression::kLz4, "lz4"}, std::pair{TestCompression::kBz2, "bz2"}}) {
    const std::string path = TempPath(std::string(name) + ".bag");
    WriteTestBag(path, CompleteRigStreams(), compression, 2000);
    absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
    ASSERT_TRUE(summary.ok()) << summary.status();
    ASSERT_EQ(summary->compression.size(), 1u) << name;
    const ChunkCompressionStats& stats = summary->compression[0];
    EXPECT_EQ(stats.compression, name);
    EXPECT_EQ(stats.chunks, summary->chunk_count);
    EXPECT_LT(stats.compressed_bytes, stats.uncompressed_bytes) << name;
    EXPECT_EQ(summary->message_count, 20u * 5 + 200 + 2 + 1) << name;
  }
}

TEST(InspectBagTest, FindsTheLongestGap) {
  const std::string path = TempPath("gap.bag");
  WriteTestBag(path, {{"/ouster/points", MessageKind::kPointCloud2, 10, 10.0},
                      {"/ouster/points", MessageKind::kPointCloud2, 10, 10.0, 5.0}});
  absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
  ASSERT_TRUE(summary.ok()) << summary.status();
  const TopicSummary* points = summary->FindTopic("/ouster/points");
  ASSERT_NE(points, nullptr);
  EXPECT_EQ(points->message_count, 20u);
  EXPECT_THAT(points->max_gap_s, DoubleNear(4.1, 1e-6));
  EXPECT_EQ(points->max_gap_start_ns, kStartNs + 900000000);
}

TEST(InspectBagTest, EmptyBagHasNoTopics) {
  const std::string path = TempPath("empty.bag");
  WriteTestBag(path, {});
  absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_TRUE(summary->topics.empty());
  EXPECT_EQ(summary->message_count, 0u);
  EXPECT_EQ(summary->duration_s(), 0.0);
}

TEST(InspectBagTest, MissingFileIsNotFound) {
  const std::string path = TempPath("does-not-exist.bag");
  absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
  EXPECT_EQ(summary.status().code(), absl::StatusCode::kNotFound);
  EXPECT_THAT(summary.status().message(), HasSubstr(path));
}

TEST(InspectBagTest, DirectoryIsNotABag) {
  const std::string path = TempPath("dir.bag");
  std::filesystem::create_directory(path);
  absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
  EXPECT_EQ(summary.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(summary.status().message(), HasSubstr("is not a ROS1 bag"));
}

TEST(InspectBagTest, InvalidProfileIsRejected) {
  const std::string path = TempPath("profile.bag");
  WriteTestBag(path, CompleteRigStreams());
  SensorProfile profile;
  profile.odometry_topic = "not a topic";
  EXPECT_EQ(InspectBag(path, profile).status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(InspectBagTest, LayoutWalkAgreesWithRosbag) {
  const std::string path = TempPath("agree.bag");
  WriteTestBag(path, CompleteRigStreams(), TestCompression::kLz4);
  absl::StatusOr<BagFileLayout> layout = ScanBagFileLayout(path);
  ASSERT_TRUE(layout.ok()) << layout.status();
  absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
  ASSERT_TRUE(summary.ok()) << summary.status();
  EXPECT_TRUE(layout->scanned);
  EXPECT_EQ(layout->indexed_messages, summary->message_count);
  EXPECT_EQ(layout->connection_count, summary->connection_count);
  EXPECT_EQ(layout->chunk_count, summary->chunk_count);
}

}  // namespace
}  // namespace orchard::bag
