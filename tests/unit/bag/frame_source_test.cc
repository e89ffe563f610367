// Copyright 2024 Orchard4D authors.
//
// StreamSession over bags written here: what the sink receives and in which
// order, image/mask pairing, and the errors for bags it cannot process.

#include "server/bag/frame_source.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <algorithm>
#include <boost/make_shared.hpp>
#include <cmath>
#include <cstring>
#include <functional>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <utility>
#include <vector>

#include "fusion/ouster_packets.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/ouster_messages.h"
#include "tests/sim/ouster_packet_encoder.h"
#include "tests/unit/bag/test_bag_writer.h"

namespace orchard::bag {
namespace {

using ::orchard::bag::testing::kTestBagStartSec;
using ::orchard::bag::testing::ReadFile;
using ::orchard::bag::testing::TempPath;
using ::orchard::bag::testing::WriteFile;
using ::testing::AllOf;
using ::testing::Contains;
using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

constexpr int kWidth = 12;
constexpr int kHeight = 8;

ros::Time Stamp(double offset_s) { return ros::Time(kTestBagStartSec) + ros::Duration(offset_s); }
double T(double offset_s) { return Stamp(offset_s).toSec(); }

std_msgs::Header Header(double offset_s, const char* frame) {
  std_msgs::Header header;
  header.stamp = Stamp(offset_s);
  header.frame_id = frame;
  return header;
}

sensor_msgs::PointField Field(const std::string& name, uint32_t offset, uint8_t type) {
  sensor_msgs::PointField field;
  field.name = name;
  field.offset = offset;
  field.datatype = type;
  field.count = 1;
  return field;
}

// ouster-ros layout, 4 beams x 16 columns, one column every 6.25 ms; points
// of beam 0 are no returns.
sensor_msgs::PointCloud2 Scan(double offset_s) {
  using sensor_msgs::PointField;
  sensor_msgs::PointCloud2 cloud;
  cloud.header = Header(offset_s, "os_sensor");
  cloud.height = 4;
  cloud.width = 16;
  cloud.fields = {
      Field("x", 0, PointField::FLOAT32),    Field("y", 4, PointField::FLOAT32),
      Field("z", 8, PointField::FLOAT32),    Field("intensity", 16, PointField::FLOAT32),
      Field("t", 20, PointField::UINT32),    Field("ring", 26, PointField::UINT16),
      Field("range", 32, PointField::UINT32)};
  cloud.point_step = 48;
  cloud.row_step = 48 * 16;
  cloud.data.assign(cloud.row_step * 4, 0);
  for (int r = 1; r < 4; ++r) {
    for (int c = 0; c < 16; ++c) {
      uint8_t* p = cloud.data.data() + r * cloud.row_step + c * 48;
      const float xyz[3] = {2.0f, 0.1f * c, 0.2f * r};
      const uint32_t t = static_cast<uint32_t>(c * 6250000);
      std::memcpy(p, xyz, 12);
      std::memcpy(p + 20, &t, 4);
    }
  }
  return cloud;
}

// An rgb8 image whose red channel is `level` everywhere.
sensor_msgs::Image Image(double offset_s, uint8_t level) {
  sensor_msgs::Image image;
  image.header = Header(offset_s, "camera");
  image.width = kWidth;
  image.height = kHeight;
  image.encoding = "rgb8";
  image.step = kWidth * 3 + 4;  // padded rows
  image.data.assign(image.step * kHeight, 0);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      uint8_t* p = image.data.data() + y * image.step + x * 3;
      p[0] = level;
      p[1] = 100;
      p[2] = 20;
    }
  }
  return image;
}

// A mono16 mask whose label `label` covers the top-left pixel.
sensor_msgs::Image Mask(double offset_s, uint16_t label, int width = kWidth) {
  sensor_msgs::Image mask;
  mask.header = Header(offset_s, "camera");
  mask.width = width;
  mask.height = kHeight;
  mask.encoding = "mono16";
  mask.step = width * 2;
  mask.data.assign(mask.step * kHeight, 0);
  std::memcpy(mask.data.data(), &label, 2);
  return mask;
}

sensor_msgs::CameraInfo Info(double offset_s) {
  sensor_msgs::CameraInfo info;
  info.header = Header(offset_s, "camera");
  info.width = kWidth;
  info.height = kHeight;
  info.distortion_model = "plumb_bob";
  info.D = {-0.1, 0.02, 0.0, 0.0, 0.0};
  info.K = {10.0, 0, 6.0, 0, 10.0, 4.0, 0, 0, 1};
  return info;
}

nav_msgs::Odometry Odometry(double offset_s) {
  nav_msgs::Odometry odometry;
  odometry.header = Header(offset_s, "camera_init");
  odometry.child_frame_id = "body";
  odometry.pose.pose.position.x = offset_s;
  odometry.pose.pose.orientation.w = 1.0;
  return odometry;
}

tf2_msgs::TFMessage Tf(double offset_s, double x) {
  tf2_msgs::TFMessage tf;
  geometry_msgs::TransformStamped t;
  t.header = Header(offset_s, "body");
  t.child_frame_id = "camera";
  t.transform.translation.x = x;
  t.transform.rotation.w = 1.0;
  tf.transforms.push_back(t);
  return tf;
}

sensor_msgs::Imu Imu(double offset_s) {
  sensor_msgs::Imu imu;
  imu.header = Header(offset_s, "os_imu");
  imu.orientation_covariance[0] = -1.0;
  imu.linear_acceleration.z = 9.81;
  return imu;
}

sensor_msgs::NavSatFix Gps(double offset_s, bool fix) {
  sensor_msgs::NavSatFix gps;
  gps.header = Header(offset_s, "gps");
  gps.status.status = fix ? 0 : -1;
  gps.latitude = 40.15;
  gps.longitude = -76.3;
  return gps;
}

// Messages written in bag-time order (ties: in the order added).
class BagBuilder {
 public:
  template <typename M>
  BagBuilder& Add(const std::string& topic, double record_offset_s, M message) {
    events_.push_back(
        {record_offset_s, events_.size(), [topic, record_offset_s, message](rosbag::Bag& bag) {
           bag.write(topic, Stamp(record_offset_s), message);
         }});
    return *this;
  }

  std::string Write(const std::string& name = "session.bag", bool lz4 = false) {
    std::stable_sort(events_.begin(), events_.end(),
                     [](const Event& a, const Event& b) { return a.time < b.time; });
    const std::string path = TempPath(name);
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Write);
    bag.setChunkThreshold(8 * 1024);
    if (lz4) bag.setCompression(rosbag::compression::LZ4);
    for (const Event& event : events_) event.write(bag);
    bag.close();
    return path;
  }

 private:
  struct Event {
    double time;
    size_t order;
    std::function<void(rosbag::Bag&)> write;
  };
  std::vector<Event> events_;
};

// The rig's streams for `seconds`: scans and odometry at 10 Hz, images with
// camera info and masks at 5 Hz (mask label = frame number + 1), IMU at
// 50 Hz, GPS at 1 Hz, /tf_static once.
struct RigOptions {
  double start_s = 0.0;
  double seconds = 1.0;
  bool masks = true;
  bool masks_first = false;  // each mask recorded before its image
  std::vector<int> images_without_mask;
  bool points = true;
  bool images = true;
  bool odometry = true;
  bool tf = true;
};

BagBuilder RigBag(const RigOptions& o) {
  BagBuilder bag;
  if (o.tf) bag.Add("/tf_static", o.start_s, Tf(o.start_s, 0.115));
  const int scans = static_cast<int>(std::lround(o.seconds * 10));
  for (int i = 0; i < scans; ++i) {
    const double t = o.start_s + 0.1 * i;
    if (o.points) bag.Add("/ouster/points", t + 0.1, Scan(t));  // recorded at the scan end
    if (o.odometry) bag.Add("/Odometry", t + 0.1, Odometry(t + 0.1));
  }
  const int images = static_cast<int>(std::lround(o.seconds * 5));
  for (int i = 0; i < images; ++i) {
    const double t = o.start_s + 0.2 * i + 0.05;
    const bool mask =
        o.masks && std::find(o.images_without_mask.begin(), o.images_without_mask.end(), i) ==
                       o.images_without_mask.end();
    if (mask && o.masks_first) bag.Add("/fruit_masks", t, Mask(t, static_cast<uint16_t>(i + 1)));
    if (o.images) {
      bag.Add("/spinnaker/image_raw", t, Image(t, static_cast<uint8_t>(10 * i)));
      bag.Add("/spinnaker/camera_info", t, Info(t));
    }
    if (mask && !o.masks_first) {
      bag.Add("/fruit_masks", t + 0.01, Mask(t, static_cast<uint16_t>(i + 1)));
    }
  }
  for (int i = 0; i < static_cast<int>(o.seconds * 50); ++i) {
    bag.Add("/ouster/imu", o.start_s + 0.02 * i, Imu(o.start_s + 0.02 * i));
  }
  for (int i = 0; i < static_cast<int>(o.seconds); ++i) {
    bag.Add("/gps/fix", o.start_s + i + 0.5, Gps(o.start_s + i + 0.5, true));
  }
  return bag;
}

// Records every call, in order.
class RecordingSink : public SensorSink {
 public:
  absl::Status OnCameraModel(const geometry::CameraModel& camera, double stamp_s) override {
    calls.push_back("camera");
    cameras.push_back(camera);
    return absl::OkStatus();
  }
  absl::Status OnStaticTransform(const std::string& parent, const std::string& child,
                                 const geometry::Pose& parent_from_child) override {
    calls.push_back("tf");
    transforms.push_back(parent + "->" + child);
    transform_x.push_back(parent_from_child.translation().x());
    return absl::OkStatus();
  }
  absl::Status OnPose(const fusion::PoseSample& pose) override {
    calls.push_back("pose");
    poses.push_back(pose);
    return absl::OkStatus();
  }
  absl::Status OnScan(fusion::LidarScan scan) override {
    calls.push_back("scan");
    scans.push_back(std::move(scan));
    return absl::OkStatus();
  }
  absl::Status OnFrame(fusion::CameraFrame frame) override {
    calls.push_back("frame");
    if (frames.size() == static_cast<size_t>(fail_on_frame)) {
      return absl::AbortedError("sink stops");
    }
    frames.push_back(std::move(frame));
    return absl::OkStatus();
  }
  absl::Status OnGps(const GpsFix& fix) override {
    gps.push_back(fix);
    return absl::OkStatus();
  }
  absl::Status OnImu(const ImuSample& sample) override {
    imu.push_back(sample);
    return absl::OkStatus();
  }

  int fail_on_frame = -1;
  std::vector<std::string> calls;
  std::vector<geometry::CameraModel> cameras;
  std::vector<std::string> transforms;
  std::vector<double> transform_x;
  std::vector<fusion::PoseSample> poses;
  std::vector<fusion::LidarScan> scans;
  std::vector<fusion::CameraFrame> frames;
  std::vector<GpsFix> gps;
  std::vector<ImuSample> imu;
};

absl::Status Stream(const std::vector<std::string>& paths, RecordingSink& sink, StreamStats& stats,
                    const StreamOptions& options = StreamOptions(),
                    const SensorProfile& profile = SensorProfile()) {
  return StreamSession(paths, profile, options, sink, &stats);
}

TEST(StreamOptionsTest, Validate) {
  EXPECT_TRUE(StreamOptions().Validate().ok());
  StreamOptions bad;
  bad.clock_jump_s = 0.0;
  EXPECT_TRUE(absl::IsInvalidArgument(bad.Validate()));
  bad = StreamOptions();
  bad.max_pair_gap_s = NAN;
  EXPECT_TRUE(absl::IsInvalidArgument(bad.Validate()));
  bad = StreamOptions();
  bad.max_pending_frames = 0;
  EXPECT_TRUE(absl::IsInvalidArgument(bad.Validate()));
}

TEST(FrameSourceTest, StreamsEveryStreamInTimeOrder) {
  const std::string path = RigBag({}).Write();
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({path}, sink, stats).ok());

  ASSERT_EQ(sink.scans.size(), 10u);
  EXPECT_DOUBLE_EQ(sink.scans[3].stamp_s, T(0.3));
  EXPECT_EQ(sink.scans[3].points.size(), 48u);  // beam 0 has no returns
  ASSERT_EQ(sink.scans[3].time_offset_s.size(), 48u);
  EXPECT_FLOAT_EQ(sink.scans[3].time_offset_s[15], 15 * 0.00625f);
  EXPECT_EQ(sink.scans[3].points[17], Eigen::Vector3f(2.0f, 0.1f, 0.4f));

  ASSERT_EQ(sink.poses.size(), 10u);
  EXPECT_DOUBLE_EQ(sink.poses[0].stamp_s, T(0.1));
  EXPECT_NEAR(sink.poses[4].map_from_body.translation().x(), 0.5, 1e-12);

  ASSERT_EQ(sink.frames.size(), 5u);
  for (size_t i = 0; i < sink.frames.size(); ++i) {
    const fusion::CameraFrame& frame = sink.frames[i];
    EXPECT_EQ(frame.index, static_cast<int64_t>(i));
    EXPECT_DOUBLE_EQ(frame.stamp_s, T(0.2 * i + 0.05));
    ASSERT_EQ(frame.bgr.type(), CV_8UC3);
    EXPECT_EQ(frame.bgr.size(), cv::Size(kWidth, kHeight));
    EXPECT_EQ(frame.bgr.at<cv::Vec3b>(5, 7), cv::Vec3b(20, 100, 10 * i));  // BGR
    ASSERT_TRUE(frame.labels.has_value());
    ASSERT_EQ(frame.labels->type(), CV_16UC1);
    EXPECT_EQ(frame.labels->at<uint16_t>(0, 0), i + 1);  // its own mask
    EXPECT_EQ(frame.labels->at<uint16_t>(1, 1), 0);
  }

  ASSERT_EQ(sink.cameras.size(), 1u);  // the same CameraInfo each frame
  EXPECT_DOUBLE_EQ(sink.cameras[0].fx, 10.0);
  EXPECT_DOUBLE_EQ(sink.cameras[0].k1, -0.1);
  EXPECT_THAT(sink.transforms, ElementsAre("body->camera"));
  EXPECT_EQ(sink.imu.size(), 50u);
  EXPECT_EQ(sink.gps.size(), 1u);

  // The camera model and the static transform come before the first frame.
  const auto first_frame = std::find(sink.calls.begin(), sink.calls.end(), "frame");
  EXPECT_LT(std::find(sink.calls.begin(), sink.calls.end(), "camera"), first_frame);
  EXPECT_LT(std::find(sink.calls.begin(), sink.calls.end(), "tf"), first_frame);
  // Topics interleave in time (not one topic after the other).
  const auto last_scan = std::find(sink.calls.rbegin(), sink.calls.rend(), "scan").base() - 1;
  EXPECT_LT(first_frame, last_scan);
  EXPECT_LT(std::find(sink.calls.begin(), sink.calls.end(), "pose"), last_scan);

  EXPECT_EQ(stats.scans, 10u);
  EXPECT_EQ(stats.points, 480u);
  EXPECT_EQ(stats.frames, 5u);
  EXPECT_EQ(stats.frames_with_labels, 5u);
  EXPECT_EQ(stats.decoded.at("/fruit_masks"), 5u);
  EXPECT_EQ(stats.messages_read.at("/ouster/imu"), 50u);
  EXPECT_EQ(stats.SkippedTotal(), 0u);
  EXPECT_GT(stats.message_bytes, 10u * 48 * 64);
  EXPECT_EQ(stats.bags, 1);
}

TEST(FrameSourceTest, MasksRecordedBeforeTheirImagesArePaired) {
  RigOptions options;
  options.masks_first = true;
  const std::string path = RigBag(options).Write();
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({path}, sink, stats).ok());
  ASSERT_EQ(sink.frames.size(), 5u);
  for (size_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(sink.frames[i].labels.has_value());
    EXPECT_EQ(sink.frames[i].labels->at<uint16_t>(0, 0), i + 1);
  }
}

TEST(FrameSourceTest, ImagesWithoutMasksAreSkippedOrDeliveredBare) {
  RigOptions options;
  options.images_without_mask = {1, 3};
  const std::string path = RigBag(options).Write();

  StreamOptions require;
  require.require_masks = true;
  RecordingSink strict;
  StreamStats strict_stats;
  ASSERT_TRUE(Stream({path}, strict, strict_stats, require).ok());
  ASSERT_EQ(strict.frames.size(), 3u);
  EXPECT_EQ(strict.frames[1].index, 1);                       // indices have no holes
  EXPECT_EQ(strict.frames[1].labels->at<uint16_t>(0, 0), 3);  // image 2's mask
  EXPECT_EQ(strict_stats.skipped.at("image without mask"), 2u);
  EXPECT_THAT(strict_stats.warnings, Contains(AllOf(HasSubstr("/spinnaker/image_raw at"),
                                                    HasSubstr("image without mask"))));

  RecordingSink lenient;
  StreamStats lenient_stats;
  ASSERT_TRUE(Stream({path}, lenient, lenient_stats).ok());
  ASSERT_EQ(lenient.frames.size(), 5u);
  EXPECT_FALSE(lenient.frames[1].labels.has_value());
  EXPECT_TRUE(lenient.frames[2].labels.has_value());
  EXPECT_EQ(lenient_stats.frames_without_labels, 2u);
  EXPECT_EQ(lenient_stats.SkippedTotal(), 0u);
}

TEST(FrameSourceTest, WithoutAMasksTopicFramesHaveNoLabelsUnlessRequired) {
  RigOptions options;
  options.masks = false;
  const std::string path = RigBag(options).Write();
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({path}, sink, stats).ok());
  ASSERT_EQ(sink.frames.size(), 5u);
  EXPECT_FALSE(sink.frames[0].labels.has_value());
  EXPECT_EQ(stats.frames_without_labels, 0u);  // not expected: no warning either

  StreamOptions require;
  require.require_masks = true;
  RecordingSink strict;
  const absl::Status status = Stream({path}, strict, stats, require);
  EXPECT_TRUE(absl::IsFailedPrecondition(status)) << status;
  EXPECT_THAT(status.message(), HasSubstr("\"masks\" segmentation backend"));
}

TEST(FrameSourceTest, MissingRequiredStreamsNameWhatIsMissing) {
  struct Case {
    RigOptions options;
    std::string missing;
  };
  RigOptions no_images;
  no_images.images = false;
  no_images.masks = false;
  RigOptions no_points;
  no_points.points = false;
  RigOptions no_odometry;
  no_odometry.odometry = false;
  for (const Case& c : {Case{no_images, "/spinnaker/image_raw"}, Case{no_points, "/ouster/points"},
                        Case{no_odometry, "/Odometry"}}) {
    SCOPED_TRACE(c.missing);
    const std::string path = RigBag(c.options).Write();
    RecordingSink sink;
    StreamStats stats;
    const absl::Status status = Stream({path}, sink, stats);
    EXPECT_TRUE(absl::IsFailedPrecondition(status)) << status;
    EXPECT_THAT(status.message(), HasSubstr(c.missing));
    EXPECT_TRUE(sink.calls.empty());
  }
}

using fusion::testing::kSmallSensorMetadata;

// The rig's bag with raw packets instead of point clouds: 10 frames a second, each of 4 packets
// recorded as their last column is measured; every pixel 2 m away but beam 0's, which has none.
BagBuilder PacketBag(const std::string& metadata, int corrupt_packet = -1) {
  RigOptions options;
  options.points = false;
  BagBuilder bag = RigBag(options);
  std_msgs::String text;
  text.data = metadata;
  bag.Add("/ouster/metadata", 0.0, text);
  absl::StatusOr<fusion::OusterSensorInfo> info = fusion::ParseOusterMetadata(kSmallSensorMetadata);
  const auto range = [](int, int row) { return row == 0 ? 0u : 2000u; };
  int n = 0;
  for (int frame = 0; frame < 10; ++frame) {
    for (int first = 0; first < 16; first += 4, ++n) {
      const uint64_t t0 = 1'000'000'000ull * frame / 10;
      std::vector<uint8_t> bytes =
          fusion::testing::EncodePacket(*info, frame, first, range, t0, 6'250'000);
      if (n == corrupt_packet) bytes.resize(100);
      bag.Add("/ouster/lidar_packets", 0.1 * frame + 0.00625 * (first + 3),
              ouster_ros::PacketMsg{bytes});
    }
  }
  return bag;
}

TEST(FrameSourceTest, RawOusterPacketsBecomeScans) {
  const std::string path = PacketBag(kSmallSensorMetadata).Write();
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({path}, sink, stats).ok());
  ASSERT_EQ(sink.scans.size(), 10u);
  EXPECT_EQ(stats.scans, 10u);
  EXPECT_EQ(stats.points, 10u * 16 * 3);
  EXPECT_EQ(stats.decoded.at("/ouster/lidar_packets"), 40u);
  EXPECT_EQ(stats.SkippedTotal(), 0u);
  for (size_t i = 0; i < sink.scans.size(); ++i) {
    const fusion::LidarScan& scan = sink.scans[i];
    EXPECT_NEAR(scan.stamp_s, T(0.1 * i), 1e-6) << i;
    ASSERT_EQ(scan.points.size(), 48u);
    // Column 0, beam 1 (level) looks along +x; beam 3 is 20 deg down.
    EXPECT_NEAR(scan.points[0].x(), 2.0f, 1e-4);
    EXPECT_NEAR(scan.points[0].z(), 0.0f, 1e-4);
    EXPECT_NEAR(scan.points[2].z(), -2.0 * std::sin(20 * M_PI / 180), 1e-4);
    EXPECT_NEAR(scan.time_offset_s.back(), 0.1 * 15 / 16, 1e-6);
  }
  // Scans interleave with the frames and poses as point clouds do.
  const auto first_frame = std::find(sink.calls.begin(), sink.calls.end(), "frame");
  const auto last_scan = std::find(sink.calls.rbegin(), sink.calls.rend(), "scan").base() - 1;
  EXPECT_LT(first_frame, last_scan);
}

TEST(FrameSourceTest, APacketThatDoesNotDecodeIsSkipped) {
  const std::string path = PacketBag(kSmallSensorMetadata, 5).Write();
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({path}, sink, stats).ok());
  ASSERT_EQ(sink.scans.size(), 10u);
  EXPECT_EQ(sink.scans[1].points.size(), 36u);  // frame 1 lost one packet's 4 columns
  EXPECT_EQ(stats.skipped.at("corrupt message"), 1u);
  EXPECT_EQ(stats.decoded.at("/ouster/lidar_packets"), 39u);
  EXPECT_THAT(stats.warnings,
              Contains(AllOf(HasSubstr("/ouster/lidar_packets at"), HasSubstr("100 bytes"))));
}

TEST(FrameSourceTest, PacketsOfAnotherSensorThanTheMetadataAreAnError) {
  std::string eight_beams = kSmallSensorMetadata;
  const std::string four = "\"pixels_per_column\": 4";
  eight_beams.replace(eight_beams.find(four), four.size(), "\"pixels_per_column\": 8");
  const std::string angles = "[10, 0, -10, -20], \"beam_azimuth_angles\": [0, 0, 0, 0]";
  eight_beams.replace(eight_beams.find(angles), angles.size(),
                      "[10, 0, -10, -20, 1, 2, 3, 4], \"beam_azimuth_angles\": [0, 0, 0, 0, 0, 0, "
                      "0, 0]");
  const std::string path = PacketBag(eight_beams).Write();
  RecordingSink sink;
  StreamStats stats;
  const absl::Status status = Stream({path}, sink, stats);
  EXPECT_TRUE(absl::IsFailedPrecondition(status)) << status;
  EXPECT_THAT(status.message(), AllOf(HasSubstr("none of the 40 lidar packets"),
                                      HasSubstr("/ouster/metadata"), HasSubstr("expected")));
  EXPECT_TRUE(sink.scans.empty());
}

TEST(FrameSourceTest, OusterMetadataThatDoesNotReadNamesTheTopic) {
  const std::string path = PacketBag(R"({"lidar_mode": "16x10"})").Write();
  RecordingSink sink;
  StreamStats stats;
  const absl::Status status = Stream({path}, sink, stats);
  EXPECT_TRUE(absl::IsInvalidArgument(status)) << status;
  EXPECT_THAT(status.message(), AllOf(HasSubstr("/ouster/metadata"), HasSubstr("data_format")));
  EXPECT_TRUE(sink.calls.empty());
}

// The connection header rosbag record writes for a publisher of M.
template <typename M>
boost::shared_ptr<ros::M_string> ConnectionHeader(const std::string& topic) {
  auto header = boost::make_shared<ros::M_string>();
  (*header)["topic"] = topic;
  (*header)["type"] = ros::message_traits::DataType<M>::value();
  (*header)["md5sum"] = ros::message_traits::MD5Sum<M>::value();
  (*header)["message_definition"] = ros::message_traits::Definition<M>::value();
  (*header)["callerid"] = "/another_node";
  return header;
}

TEST(FrameSourceTest, WrongMessageTypeOnATopicIsNamed) {
  // A second publisher puts Images on the points topic (its own connection).
  const std::string path = RigBag({}).Write();
  {
    rosbag::Bag bag;
    bag.open(path, rosbag::bagmode::Append);
    bag.write("/ouster/points", Stamp(0.55), Image(0.55, 1),
              ConnectionHeader<sensor_msgs::Image>("/ouster/points"));
    bag.close();
  }
  RecordingSink sink;
  StreamStats stats;
  const absl::Status status = Stream({path}, sink, stats);
  EXPECT_TRUE(absl::IsInvalidArgument(status)) << status;
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("/ouster/points at 1718000000.55"), HasSubstr("sensor_msgs/Image"),
                    HasSubstr("expected sensor_msgs/PointCloud2")));
  EXPECT_GT(sink.scans.size(), 0u);  // streamed up to there

  // Written under the points connection, the Image bytes do not deserialize.
  BagBuilder same_connection = RigBag({});
  same_connection.Add("/ouster/points", 0.55, Image(0.55, 1));
  const std::string garbled = same_connection.Write();
  RecordingSink garbled_sink;
  const absl::Status garbled_status = Stream({garbled}, garbled_sink, stats);
  EXPECT_TRUE(absl::IsDataLoss(garbled_status)) << garbled_status;
  EXPECT_THAT(garbled_status.message(),
              AllOf(HasSubstr(garbled), HasSubstr("/ouster/points at 1718000000.55"),
                    HasSubstr("sensor_msgs/PointCloud2")));

  // A profile topic of the wrong type altogether fails before streaming.
  BagBuilder odd;
  odd.Add("/Odometry", 0.0, Imu(0.0));
  odd.Add("/ouster/points", 0.1, Scan(0.0));
  odd.Add("/spinnaker/image_raw", 0.1, Image(0.1, 1));
  RecordingSink none;
  const absl::Status odd_status = Stream({odd.Write()}, none, stats);
  EXPECT_TRUE(absl::IsFailedPrecondition(odd_status)) << odd_status;
  EXPECT_THAT(odd_status.message(), AllOf(HasSubstr("/Odometry"), HasSubstr("sensor_msgs/Imu")));
}

TEST(FrameSourceTest, UnsupportedImageEncodingNamesTopicStampAndEncoding) {
  BagBuilder bag = RigBag({});
  sensor_msgs::Image yuv = Image(0.5, 1);
  yuv.encoding = "yuv422";
  bag.Add("/spinnaker/image_raw", 0.5, yuv);
  RecordingSink sink;
  StreamStats stats;
  const absl::Status status = Stream({bag.Write()}, sink, stats);
  EXPECT_TRUE(absl::IsInvalidArgument(status)) << status;
  EXPECT_THAT(status.message(),
              AllOf(HasSubstr("/spinnaker/image_raw at 1718000000.5"), HasSubstr("'yuv422'")));
}

TEST(FrameSourceTest, CorruptImagePayloadIsSkippedAndCounted) {
  BagBuilder bag = RigBag({});
  sensor_msgs::Image short_image = Image(0.5, 1);
  short_image.data.resize(10);
  bag.Add("/spinnaker/image_raw", 0.5, short_image);
  bag.Add("/fruit_masks", 0.5, Mask(0.5, 9));
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({bag.Write()}, sink, stats).ok());
  EXPECT_EQ(sink.frames.size(), 5u);
  EXPECT_EQ(stats.skipped.at("corrupt message"), 1u);
  EXPECT_THAT(stats.warnings, Contains(HasSubstr("/spinnaker/image_raw at 1718000000.5")));
}

// Scans and odometry around one image at 0.2 s, nothing else.
BagBuilder Minimal() {
  BagBuilder bag;
  for (double t : {0.0, 0.3}) {
    bag.Add("/ouster/points", t + 0.1, Scan(t));
    bag.Add("/Odometry", t + 0.1, Odometry(t + 0.1));
  }
  return bag;
}

TEST(FrameSourceTest, MaskOfAnotherSizeIsNotAttached) {
  BagBuilder bag = Minimal();
  bag.Add("/spinnaker/image_raw", 0.2, Image(0.2, 1));
  bag.Add("/fruit_masks", 0.2, Mask(0.2, 4, kWidth + 2));
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({bag.Write()}, sink, stats).ok());
  ASSERT_EQ(sink.frames.size(), 1u);
  EXPECT_FALSE(sink.frames[0].labels.has_value());
  EXPECT_EQ(stats.skipped.at("mask size mismatch"), 1u);
}

TEST(FrameSourceTest, BackwardClockJumpsAreSkippedWithAWarning) {
  BagBuilder bag = RigBag({});
  // Recorded in order, but the header stamps of two scans and one image step
  // 100 s back; one odometry message repeats a stamp slightly out of order.
  bag.Add("/ouster/points", 0.42, Scan(-99.5));
  bag.Add("/ouster/points", 0.44, Scan(-99.4));
  bag.Add("/Odometry", 0.46, Odometry(0.35));
  bag.Add("/spinnaker/image_raw", 0.47, Image(-99.0, 1));
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({bag.Write()}, sink, stats).ok());
  EXPECT_EQ(sink.scans.size(), 10u);
  EXPECT_EQ(sink.frames.size(), 5u);
  EXPECT_EQ(stats.skipped.at("clock jump"), 3u);
  EXPECT_EQ(stats.skipped.at("out of order"), 1u);
  EXPECT_THAT(stats.warnings, Contains(AllOf(HasSubstr("/ouster/points at 1717999900.5"),
                                             HasSubstr("clock jump"))));
  for (size_t i = 1; i < sink.scans.size(); ++i) {
    EXPECT_GT(sink.scans[i].stamp_s, sink.scans[i - 1].stamp_s);
  }
}

TEST(FrameSourceTest, SeveralBagsAreOneSession) {
  RigOptions first;
  RigOptions second;
  second.start_s = 1.0;
  second.masks_first = true;
  const std::string a = RigBag(first).Write("a.bag");
  const std::string b = RigBag(second).Write("b.bag");  // repeats /tf_static and CameraInfo
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({a, b}, sink, stats).ok());
  EXPECT_EQ(sink.scans.size(), 20u);
  ASSERT_EQ(sink.frames.size(), 10u);
  for (size_t i = 0; i < 10; ++i) EXPECT_EQ(sink.frames[i].index, static_cast<int64_t>(i));
  EXPECT_EQ(sink.transforms.size(), 1u);
  EXPECT_EQ(sink.cameras.size(), 1u);
  EXPECT_EQ(stats.bags, 2);

  // In the wrong order: an error before anything is delivered.
  RecordingSink reversed;
  const absl::Status status = Stream({b, a}, reversed, stats);
  EXPECT_TRUE(absl::IsInvalidArgument(status)) << status;
  EXPECT_THAT(status.message(), HasSubstr("time order"));
  EXPECT_TRUE(reversed.calls.empty());
}

TEST(FrameSourceTest, ChangedTransformsAndIntrinsicsAreDeliveredAgain) {
  BagBuilder bag = RigBag({});
  bag.Add("/tf_static", 0.5, Tf(0.5, 0.2));
  sensor_msgs::CameraInfo changed = Info(0.45);
  changed.K[0] = 11.0;
  bag.Add("/spinnaker/camera_info", 0.45, changed);
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({bag.Write()}, sink, stats).ok());
  EXPECT_THAT(sink.transform_x, ElementsAre(0.115, 0.2));
  ASSERT_GE(sink.cameras.size(), 3u);  // 10 -> 11 -> 10 again
  EXPECT_DOUBLE_EQ(sink.cameras[1].fx, 11.0);
}

TEST(FrameSourceTest, UnusableCameraInfoIsAnErrorUnlessTheProfileHasIntrinsics) {
  BagBuilder bag = RigBag({});
  sensor_msgs::CameraInfo k3 = Info(0.45);
  k3.D[4] = 0.3;
  bag.Add("/spinnaker/camera_info", 0.45, k3);
  const std::string path = bag.Write();
  RecordingSink sink;
  StreamStats stats;
  const absl::Status status = Stream({path}, sink, stats);
  EXPECT_TRUE(absl::IsInvalidArgument(status)) << status;
  EXPECT_THAT(status.message(), AllOf(HasSubstr("/spinnaker/camera_info at"), HasSubstr("k3")));

  SensorProfile with_intrinsics;
  with_intrinsics.camera_intrinsics_provided = true;
  RecordingSink tolerant;
  ASSERT_TRUE(Stream({path}, tolerant, stats, StreamOptions(), with_intrinsics).ok());
  EXPECT_EQ(tolerant.frames.size(), 5u);
  EXPECT_EQ(stats.skipped.at("unusable camera info"), 1u);
}

TEST(FrameSourceTest, GpsWithoutFixIsSkipped) {
  BagBuilder bag = RigBag({});
  bag.Add("/gps/fix", 0.7, Gps(0.7, false));
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({bag.Write()}, sink, stats).ok());
  EXPECT_EQ(sink.gps.size(), 1u);
  EXPECT_EQ(stats.skipped.at("gps without fix"), 1u);
}

TEST(FrameSourceTest, CompressedImagesAndPngMasks) {
  BagBuilder bag = Minimal();
  cv::Mat bgr(kHeight, kWidth, CV_8UC3, cv::Scalar(30, 60, 90));
  sensor_msgs::CompressedImage image;
  image.header = Header(0.2, "camera");
  image.format = "bgr8; png compressed";
  cv::imencode(".png", bgr, image.data);
  cv::Mat labels(kHeight, kWidth, CV_16UC1, cv::Scalar(0));
  labels.at<uint16_t>(3, 4) = 700;
  sensor_msgs::CompressedImage mask;
  mask.header = Header(0.2, "camera");
  mask.format = "mono16; png compressed";
  cv::imencode(".png", labels, mask.data);
  bag.Add("/spinnaker/image_raw", 0.2, image);
  bag.Add("/fruit_masks", 0.2, mask);
  RecordingSink sink;
  StreamStats stats;
  ASSERT_TRUE(Stream({bag.Write()}, sink, stats).ok());
  ASSERT_EQ(sink.frames.size(), 1u);
  EXPECT_EQ(sink.frames[0].bgr.at<cv::Vec3b>(2, 2), cv::Vec3b(30, 60, 90));
  ASSERT_TRUE(sink.frames[0].labels.has_value());
  EXPECT_EQ(sink.frames[0].labels->at<uint16_t>(3, 4), 700);
}

TEST(FrameSourceTest, CorruptAndMissingBagsAreErrorsNamingTheFile) {
  const std::string path = RigBag({}).Write("lz4.bag", true);
  const std::string bytes = ReadFile(path);
  const std::string truncated = TempPath("truncated.bag");
  WriteFile(truncated, bytes.substr(0, bytes.size() / 2));
  RecordingSink sink;
  StreamStats stats;
  const absl::Status status = Stream({truncated}, sink, stats);
  EXPECT_TRUE(absl::IsDataLoss(status)) << status;
  EXPECT_THAT(status.message(), HasSubstr(truncated));

  // Damage inside a chunk (past the header): the index is intact, the data is not.
  std::string damaged = bytes;
  for (size_t i = bytes.size() / 3; i < bytes.size() / 3 + 4096; ++i) damaged[i] = '\x5a';
  const std::string corrupt = TempPath("corrupt.bag");
  WriteFile(corrupt, damaged);
  RecordingSink partial;
  const absl::Status corrupt_status = Stream({corrupt}, partial, stats);
  EXPECT_FALSE(corrupt_status.ok());
  EXPECT_THAT(corrupt_status.message(), HasSubstr(corrupt));

  const absl::Status missing = Stream({TempPath("nope.bag")}, sink, stats);
  EXPECT_TRUE(absl::IsNotFound(missing)) << missing;
  EXPECT_TRUE(absl::IsInvalidArgument(Stream({}, sink, stats)));
}

TEST(FrameSourceTest, SinkErrorsStopTheStream) {
  const std::string path = RigBag({}).Write();
  RecordingSink sink;
  sink.fail_on_frame = 2;
  StreamStats stats;
  const absl::Status status = Stream({path}, sink, stats);
  EXPECT_TRUE(absl::IsAborted(status)) << status;
  EXPECT_EQ(sink.frames.size(), 2u);
}

}  // namespace
}  // namespace orchard::bag
