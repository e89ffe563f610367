// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_error.h"

#include <rosbag/exceptions.h>

#include <new>
#include <stdexcept>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace orchard::bag {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

template <typename Exception>
absl::Status Thrown(const Exception& exception) {
  return RunGuarded("x.bag", [&]() -> absl::Status { throw exception; });
}

TEST(BagErrorTest, RosbagExceptionsBecomeStatusesNamingTheFile) {
  absl::Status status = Thrown(rosbag::BagUnindexedException());
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("x.bag"), HasSubstr("truncated or unindexed")));

  status = Thrown(rosbag::BagIOException("Error reading version line"));
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(status.message(), HasSubstr("x.bag is not a ROS1 bag"));

  status = Thrown(rosbag::BagFormatException("Expected CHUNK op not found"));
  EXPECT_EQ(status.code(), absl::StatusCode::kDataLoss);
  EXPECT_THAT(status.message(), AllOf(HasSubstr("x.bag is corrupt"), HasSubstr("CHUNK")));

  status = Thrown(rosbag::BagException("Unsupported bag file version: 3.0"));
  EXPECT_EQ(status.code(), absl::StatusCode::kInvalidArgument);
}

TEST(BagErrorTest, OtherExceptionsAreCaughtToo) {
  EXPECT_EQ(Thrown(std::runtime_error("Time is out of dual 32-bit range")).code(),
            absl::StatusCode::kDataLoss);
  EXPECT_EQ(Thrown(std::bad_alloc()).code(), absl::StatusCode::kResourceExhausted);
  EXPECT_EQ(Thrown(std::logic_error("bug")).code(), absl::StatusCode::kInternal);
  EXPECT_EQ(Thrown(42).code(), absl::StatusCode::kUnknown);
  EXPECT_TRUE(RunGuarded("x.bag", [] { return absl::OkStatus(); }).ok());
}

}  // namespace
}  // namespace orchard::bag
