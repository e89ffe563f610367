// Copyright 2024 Orchard4D authors.

#include "tests/unit/bag/test_bag_writer.h"

#include <geometry_msgs/TransformStamped.h>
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
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gtest/gtest.h"

namespace orchard::bag::testing {
namespace {

struct Event {
  ros::Time time;
  const TestStream* stream;
  int index;
};

std_msgs::Header Header(const ros::Time& time, const char* frame) {
  std_msgs::Header header;
  header.stamp = time;
  header.frame_id = frame;
  return header;
}

void WriteOne(rosbag::Bag& bag, const Event& event, int cloud_points) {
  const std::string& topic = event.stream->topic;
  const ros::Time& t = event.time;
  switch (event.stream->kind) {
    case MessageKind::kPointCloud2: {
      sensor_msgs::PointCloud2 cloud;
      cloud.header = Header(t, "os_sensor");
      cloud.height = 1;
      cloud.width = cloud_points;
      for (const char* name : {"x", "y", "z"}) {
        sensor_msgs::PointField field;
        field.name = name;
        field.offset = static_cast<uint32_t>(cloud.fields.size() * 4);
        field.datatype = sensor_msgs::PointField::FLOAT32;
        field.count = 1;
        cloud.fields.push_back(field);
      }
      cloud.point_step = 12;
      cloud.row_step = cloud.point_step * cloud.width;
      cloud.data.assign(cloud.row_step, static_cast<uint8_t>(event.index));
      cloud.is_dense = true;
      bag.write(topic, t, cloud);
      return;
    }
    case MessageKind::kImage: {
      sensor_msgs::Image image;
      image.header = Header(t, "camera");
      image.width = 8;
      image.height = 6;
      image.encoding = "rgb8";
      image.step = image.width * 3;
      image.data.assign(image.step * image.height, 100);
      bag.write(topic, t, image);
      return;
    }
    case MessageKind::kCompressedImage: {
      sensor_msgs::CompressedImage image;
      image.header = Header(t, "camera");
      image.format = "jpeg";
      image.data.assign(32, 7);
      bag.write(topic, t, image);
      return;
    }
    case MessageKind::kCameraInfo: {
      sensor_msgs::CameraInfo info;
      info.header = Header(t, "camera");
      info.width = 2048;
      info.height = 2448;
      info.K = {1408.32, 0, 1249.03, 0, 1407.65, 1032.24, 0, 0, 1};
      bag.write(topic, t, info);
      return;
    }
    case MessageKind::kOdometry: {
      nav_msgs::Odometry odometry;
      odometry.header = Header(t, "camera_init");
      odometry.child_frame_id = "body";
      odometry.pose.pose.position.x = 0.1 * event.index;
      odometry.pose.pose.orientation.w = 1.0;
      bag.write(topic, t, odometry);
      return;
    }
    case MessageKind::kImu: {
      sensor_msgs::Imu imu;
      imu.header = Header(t, "os_imu");
      imu.orientation.w = 1.0;
      imu.linear_acceleration.z = 9.81;
      bag.write(topic, t, imu);
      return;
    }
    case MessageKind::kNavSatFix: {
      sensor_msgs::NavSatFix fix;
      fix.header = Header(t, "gps");
      fix.latitude = 42.0;
      fix.longitude = -85.0;
      bag.write(topic, t, fix);
      return;
    }
    case MessageKind::kTfStatic: {
      tf2_msgs::TFMessage tf;
      geometry_msgs::TransformStamped transform;
      transform.header = Header(t, "body");
      transform.child_frame_id = "camera";
      transform.transform.rotation.w = 1.0;
      tf.transforms.push_back(transform);
      bag.write(topic, t, tf);
      return;
    }
    case MessageKind::kString: {
      std_msgs::String text;
      text.data = "{\"lidar_mode\": \"1024x10\"}";
      bag.write(topic, t, text);
      return;
    }
  }
}

}  // namespace

void WriteTestBag(const std::string& path, const std::vector<TestStream>& streams,
                  TestCompression compression, int cloud_points) {
  std::vector<Event> events;
  for (const TestStream& stream : streams) {
    for (int i = 0; i < stream.count; ++i) {
      const double offset = stream.start_offset_s + i / stream.rate_hz;
      events.push_back({ros::Time(kTestBagStartSec) + ros::Duration(offset), &stream, i});
    }
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.time < b.time; });
  rosbag::Bag bag;
  bag.open(path, rosbag::bagmode::Write);
  switch (compression) {
    case TestCompression::kNone:
      break;
    case TestCompression::kLz4:
      bag.setCompression(rosbag::compression::LZ4);
      break;
    case TestCompression::kBz2:
      bag.setCompression(rosbag::compression::BZ2);
      break;
  }
  bag.setChunkThreshold(16 * 1024);  // several chunks even for small bags
  for (const Event& event : events) WriteOne(bag, event, cloud_points);
  bag.close();
}

std::vector<TestStream> CompleteRigStreams() {
  return {
      {"/ouster/points", MessageKind::kPointCloud2, 20, 10.0},
      {"/spinnaker/image_raw", MessageKind::kImage, 20, 10.0, 0.02},
      {"/spinnaker/camera_info", MessageKind::kCameraInfo, 20, 10.0, 0.02},
      {"/Odometry", MessageKind::kOdometry, 20, 10.0, 0.01},
      {"/ouster/imu", MessageKind::kImu, 200, 100.0},
      {"/gps/fix", MessageKind::kNavSatFix, 2, 1.0},
      {"/fruit_masks", MessageKind::kImage, 20, 10.0, 0.03},
      {"/tf_static", MessageKind::kTfStatic, 1, 1.0},
  };
}

// One directory per test process, removed when the process exits.
class TempDirectory {
 public:
  TempDirectory() {
    const std::string base = ::testing::TempDir();
    path_ = base + (base.empty() || base.back() == '/' ? "" : "/") + "orchard_bag_test_" +
            std::to_string(getpid());
    std::filesystem::create_directories(path_);
  }
  ~TempDirectory() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

std::string TempPath(const std::string& name) {
  static TempDirectory* const directory = [] {
    static TempDirectory instance;
    return &instance;
  }();
  static std::atomic<int> counter{0};
  return directory->path() + "/" + std::to_string(counter++) + "_" + name;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

void WriteFile(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace orchard::bag::testing
