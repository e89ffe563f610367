#include "server/jobs/async_sink.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace orchard::jobs {
namespace {

class RecordingSink : public bag::SensorSink {
 public:
  absl::Status OnCameraModel(const geometry::CameraModel&, double) override { return Note('c'); }
  absl::Status OnStaticTransform(const std::string&, const std::string&,
                                 const geometry::Pose&) override {
    return Note('t');
  }
  absl::Status OnPose(const fusion::PoseSample&) override { return Note('p'); }
  absl::Status OnGps(const bag::GpsFix& fix) override {
    latitude_sum += fix.latitude_deg;
    return Note('g');
  }
  absl::Status OnScan(fusion::LidarScan scan) override {
    points += static_cast<int>(scan.points.size());
    return Note('s');
  }
  absl::Status OnFrame(fusion::CameraFrame frame) override {
    if (frame.index == fail_at_frame) return absl::InvalidArgumentError("bad frame");
    return Note('f');
  }

  std::string order;
  int points = 0;
  double latitude_sum = 0.0;
  int64_t fail_at_frame = -1;

 private:
  absl::Status Note(char c) {
    order.push_back(c);
    return absl::OkStatus();
  }
};

TEST(AsyncSinkTest, DeliversEverythingInOrder) {
  RecordingSink inner;
  {
    AsyncSink sink(&inner, 2);
    for (int i = 0; i < 50; ++i) {
      ASSERT_TRUE(sink.OnPose({}).ok());
      bag::GpsFix fix;
      fix.latitude_deg = 1.0;
      ASSERT_TRUE(sink.OnGps(fix).ok());
      fusion::LidarScan scan;
      scan.points.resize(3);
      ASSERT_TRUE(sink.OnScan(std::move(scan)).ok());
      fusion::CameraFrame frame;
      frame.index = i;
      ASSERT_TRUE(sink.OnFrame(std::move(frame)).ok());
    }
    EXPECT_TRUE(sink.Close().ok());
  }
  std::string expected;
  for (int i = 0; i < 50; ++i) expected += "pgsf";
  EXPECT_EQ(inner.order, expected);
  EXPECT_EQ(inner.points, 150);
  EXPECT_EQ(inner.latitude_sum, 50.0);
}

TEST(AsyncSinkTest, TheFirstErrorStopsDeliveryAndIsReturned) {
  RecordingSink inner;
  inner.fail_at_frame = 3;
  AsyncSink sink(&inner, 4);
  absl::Status first_error;
  for (int i = 0; i < 100 && first_error.ok(); ++i) {
    fusion::CameraFrame frame;
    frame.index = i;
    first_error = sink.OnFrame(std::move(frame));
  }
  const absl::Status closed = sink.Close();
  EXPECT_EQ(closed.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(closed.message(), "bad frame");
  EXPECT_EQ(inner.order, "fff");
}

}  // namespace
}  // namespace orchard::jobs
