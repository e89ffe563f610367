// Copyright 2024 Orchard4D authors.
//
// Damaged and foreign files: every one gives a status naming the file (or,
// when the damage is outside what the index reads, a summary) and none
// crashes the reader.

#include "server/bag/bag_file_layout.h"

#include <filesystem>
#include <random>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/bag_summary.h"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::CompleteRigStreams;
using ::orchard::bag::testing::ReadFile;
using ::orchard::bag::testing::TempPath;
using ::orchard::bag::testing::TestCompression;
using ::orchard::bag::testing::WriteFile;
using ::orchard::bag::testing::WriteTestBag;
using ::testing::AllOf;
using ::testing::HasSubstr;

absl::Status InspectStatus(const std::string& path) {
  return InspectBag(path, SensorProfile::OrchardRig()).status();
}

std::string GoodBagBytes(TestCompression compression = TestCompression::kNone) {
  const std::string path = TempPath("good.bag");
  WriteTestBag(path, CompleteRigStreams(), compression);
  return ReadFile(path);
}

TEST(DamagedBagTest, GarbageIsNotABag) {
  const std::string path = TempPath("garbage.bag");
  std::mt19937 random(7);
  std::string bytes(5000, '\0');
  for (char& c : bytes) c = static_cast<char>(random());
  WriteFile(path, bytes);
  const absl::Status status = InspectStatus(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path), HasSubstr("is not a ROS1 bag")));
}

TEST(DamagedBagTest, TextFileIsNotABag) {
  const std::string path = TempPath("notes.txt");
  WriteFile(path, "lidar: /ouster/points\n");
  const absl::Status status = InspectStatus(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), AllOf(HasSubstr(path), HasSubstr("is not a ROS1 bag")));
}

TEST(DamagedBagTest, EmptyFileIsNotABag) {
  const std::string path = TempPath("empty-file.bag");
  WriteFile(path, "");
  const absl::Status status = InspectStatus(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("empty"));
}

TEST(DamagedBagTest, UnknownFormatVersionIsNamed) {
  const std::string path = TempPath("v3.bag");
  WriteFile(path, "#ROSBAG V3.0\n" + std::string(100, ' '));
  const absl::Status status = InspectStatus(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("3.0"));
}

TEST(DamagedBagTest, BagTruncatedToHalfIsDataLoss) {
  for (TestCompression compression : {TestCompression::kNone, TestCompression::kLz4}) {
    const std::string bytes = GoodBagBytes(compression);
    const std::string path = TempPath("half.bag");
    WriteFile(path, bytes.substr(0, bytes.size() / 2));
    const absl::Status status = InspectStatus(path);
    EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
    EXPECT_THAT(status.message(), AllOf(HasSubstr(path), HasSubstr("is truncated or unindexed")));
  }
}

TEST(DamagedBagTest, BagCutInsideItsHeaderIsTruncated) {
  const std::string bytes = GoodBagBytes();
  for (size_t length : {5u, 13u, 100u, 4000u}) {
    const std::string path = TempPath("cut.bag");
    WriteFile(path, bytes.substr(0, length));
    const absl::Status status = InspectStatus(path);
    EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << length;
    EXPECT_THAT(status.message(), HasSubstr("truncated")) << length;
  }
}

TEST(DamagedBagTest, BagCutInsideItsIndexIsTruncated) {
  const std::string good = TempPath("index.bag");
  WriteTestBag(good, CompleteRigStreams());
  absl::StatusOr<BagFileLayout> layout = ScanBagFileLayout(good);
  ASSERT_TRUE(layout.ok()) << layout.status();
  const std::string bytes = ReadFile(good);
  const uint64_t index = layout->index_position;
  for (uint64_t length :
       {index + 1, index + 30, (index + bytes.size()) / 2, uint64_t{bytes.size()} - 1}) {
    const std::string path = TempPath("index-cut.bag");
    WriteFile(path, bytes.substr(0, length));
    const absl::Status status = InspectStatus(path);
    EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss) << length;
    EXPECT_THAT(status.message(), HasSubstr("truncated or unindexed")) << length;
  }
}

TEST(DamagedBagTest, UnindexedBagIsDataLoss) {
  std::string bytes = GoodBagBytes();
  const size_t field = bytes.find("index_pos=");
  ASSERT_NE(field, std::string::npos);
  bytes.replace(field + 10, 8, std::string(8, '\0'));  // as while recording
  const std::string path = TempPath("unindexed.bag");
  WriteFile(path, bytes);
  const absl::Status status = InspectStatus(path);
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr(path), HasSubstr("truncated or unindexed"), HasSubstr("reindex")));
}

TEST(DamagedBagTest, AppendedBytesDoNotMatter) {
  const std::string bytes = GoodBagBytes();
  std::mt19937 random(11);
  for (int trial = 0; trial < 20; ++trial) {
    std::string tail(1 + random() % 3000, '\0');
    for (char& c : tail) c = static_cast<char>(random());
    const std::string path = TempPath("appended.bag");
    WriteFile(path, bytes + tail);
    absl::StatusOr<BagSummary> summary = InspectBag(path, SensorProfile::OrchardRig());
    ASSERT_TRUE(summary.ok()) << summary.status();
    EXPECT_EQ(summary->message_count, 20u * 5 + 200 + 2 + 1);
  }
}

// Flips bytes where the reader looks (file header, chunk headers, index) and
// elsewhere: each attempt ends in a status (error naming the file, or a
// summary), never a crash, hang or exception.
TEST(DamagedBagFuzzTest, FlippedBytesNeverCrash) {
  for (TestCompression compression : {TestCompression::kNone, TestCompression::kLz4}) {
    const std::string good = TempPath("fuzz-base.bag");
    WriteTestBag(good, CompleteRigStreams(), compression);
    const std::string bytes = ReadFile(good);
    absl::StatusOr<BagFileLayout> layout = ScanBagFileLayout(good);
    ASSERT_TRUE(layout.ok());
    const size_t index = layout->index_position;

    std::mt19937 random(compression == TestCompression::kNone ? 1 : 2);
    int errors = 0;
    for (int trial = 0; trial < 300; ++trial) {
      std::string damaged = bytes;
      const int flips = 1 + static_cast<int>(random() % 4);
      for (int f = 0; f < flips; ++f) {
        size_t at = 0;
        switch (trial % 4) {
          case 0:  // version line and file header record
            at = random() % 4200;
            break;
          case 1:  // the index at the end
            at = index + random() % (damaged.size() - index);
            break;
          case 2:  // the first chunk's header region
            at = 4117 + random() % 200;
            break;
          default:  // anywhere
            at = random() % damaged.size();
            break;
        }
        damaged[at] = static_cast<char>(damaged[at] ^ (1u << (random() % 8)));
      }
      const std::string path = TempPath("fuzz.bag");
      WriteFile(path, damaged);
      absl::StatusOr<BagSummary> summary;
      ASSERT_NO_THROW(summary = InspectBag(path, SensorProfile::OrchardRig()));
      if (!summary.ok()) {
        ++errors;
        EXPECT_THAT(summary.status().message(), HasSubstr(path));
      }
      std::filesystem::remove(path);
    }
    EXPECT_GT(errors, 0);  // the damage was seen at least sometimes
  }
}

TEST(DamagedBagFuzzTest, RandomTruncationsNeverCrash) {
  const std::string bytes = GoodBagBytes(TestCompression::kBz2);
  std::mt19937 random(5);
  for (int trial = 0; trial < 100; ++trial) {
    const std::string path = TempPath("fuzz-cut.bag");
    WriteFile(path, bytes.substr(0, random() % bytes.size()));
    absl::Status status;
    ASSERT_NO_THROW(status = InspectStatus(path));
    EXPECT_FALSE(status.ok());
    EXPECT_THAT(status.message(), HasSubstr(path));
    std::filesystem::remove(path);
  }
}

}  // namespace
}  // namespace orchard::bag
