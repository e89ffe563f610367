#include "tests/integration/test_bags.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <vector>

#include "fusion/ouster_packets.h"
#include "server/bag/ouster_messages.h"
#include "tests/sim/ouster_packet_encoder.h"

namespace orchard::integration {
namespace {

// A tiny deterministic generator (no dependence on the library's engines).
class Lcg {
 public:
  explicit Lcg(uint32_t seed) : state_(seed * 2654435761u + 1u) {}
  uint32_t Next() {
    state_ = state_ * 1664525u + 1013904223u;
    return state_;
  }
  float Uniform(float lo, float hi) {
    return lo + (hi - lo) * static_cast<float>(Next() >> 8) / static_cast<float>(1 << 24);
  }

 private:
  uint32_t state_;
};

sensor_msgs::PointCloud2 MakeScan(const TestBagOptions& o, const ros::Time& stamp, Lcg& rng) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.stamp = stamp;
  cloud.header.frame_id = "os_sensor";
  cloud.height = 1;
  cloud.width = static_cast<uint32_t>(o.points_per_scan);
  const char* names[] = {"x", "y", "z", "intensity"};
  for (uint32_t i = 0; i < 4; ++i) {
    sensor_msgs::PointField field;
    field.name = names[i];
    field.offset = 4 * i;
    field.datatype = sensor_msgs::PointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back(field);
  }
  cloud.is_bigendian = false;
  cloud.point_step = 16;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = true;
  cloud.data.resize(static_cast<size_t>(cloud.row_step));
  auto* values = reinterpret_cast<float*>(cloud.data.data());
  for (int p = 0; p < o.points_per_scan; ++p) {
    values[4 * p + 0] = rng.Uniform(0.5f, 8.0f);
    values[4 * p + 1] = rng.Uniform(-4.0f, 4.0f);
    values[4 * p + 2] = rng.Uniform(-1.0f, 3.0f);
    values[4 * p + 3] = rng.Uniform(0.0f, 255.0f);
  }
  return cloud;
}

sensor_msgs::Image MakeImage(const TestBagOptions& o, const ros::Time& stamp, Lcg& rng) {
  sensor_msgs::Image image;
  image.header.stamp = stamp;
  image.header.frame_id = "camera";
  image.width = static_cast<uint32_t>(o.image_width);
  image.height = static_cast<uint32_t>(o.image_height);
  image.encoding = o.image_encoding;
  image.step = image.width * 3;
  image.data.resize(static_cast<size_t>(image.step) * image.height);
  for (auto& byte : image.data) byte = static_cast<uint8_t>(rng.Next() >> 24);
  return image;
}

sensor_msgs::CameraInfo MakeCameraInfo(const TestBagOptions& o, const ros::Time& stamp) {
  sensor_msgs::CameraInfo info;
  info.header.stamp = stamp;
  info.header.frame_id = "camera";
  info.width = static_cast<uint32_t>(o.image_width);
  info.height = static_cast<uint32_t>(o.image_height);
  info.distortion_model = "plumb_bob";
  info.D = {0, 0, 0, 0, 0};
  const double f = o.image_width;
  info.K = {f, 0, o.image_width / 2.0, 0, f, o.image_height / 2.0, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {f, 0, o.image_width / 2.0, 0, 0, f, o.image_height / 2.0, 0, 0, 0, 1, 0};
  return info;
}

geometry_msgs::TransformStamped Transform(const ros::Time& stamp, const std::string& parent,
                                          const std::string& child, double qx, double qy, double qz,
                                          double qw) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  t.transform.rotation.x = qx;
  t.transform.rotation.y = qy;
  t.transform.rotation.z = qz;
  t.transform.rotation.w = qw;
  return t;
}

nav_msgs::Odometry MakeOdometry(const ros::Time& stamp, double t) {
  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = "camera_init";
  odom.child_frame_id = "body";
  odom.pose.pose.position.x = 0.5 * t;  // Driving down the row at 0.5 m/s.
  odom.pose.pose.position.y = 0;
  odom.pose.pose.position.z = 0;
  odom.pose.pose.orientation.w = 1;
  odom.twist.twist.linear.x = 0.5;
  return odom;
}

}  // namespace

const char* const kTestOusterMetadata = fusion::testing::kSmallSensorMetadata;

int64_t WriteTestBag(const std::string& path, const TestBagOptions& o) {
  Lcg rng(o.seed);
  const ros::Time start(1718180000, 0);  // 2024-06-12.
  {
    rosbag::Bag bag(path, rosbag::bagmode::Write);
    auto each = [&](double hz, auto&& write) {
      const int n = static_cast<int>(o.duration_s * hz);
      for (int i = 0; i < n; ++i) {
        const double t = i / hz;
        write(start + ros::Duration(t), t);
      }
    };
    // rosbag wants non-decreasing times per chunk only loosely; writing each
    // topic in time order is enough for a readable, indexed bag.
    if (o.tf_static) {
      tf2_msgs::TFMessage tf;
      // The rig's camera looks along body x (see tests/sim/README.md).
      tf.transforms.push_back(Transform(start, "body", "camera", 0.7071, 0, 0.7071, 0));
      tf.transforms.push_back(Transform(start, "body", "os_sensor", 0, 0, 0, 1));
      bag.write("/tf_static", start, tf);
    }
    if (o.odometry) {
      each(o.odometry_hz,
           [&](const ros::Time& s, double t) { bag.write("/Odometry", s, MakeOdometry(s, t)); });
    }
    each(o.camera_hz, [&](const ros::Time& s, double) {
      bag.write("/spinnaker/camera_info", s, MakeCameraInfo(o, s));
      bag.write("/spinnaker/image_raw", s, MakeImage(o, s, rng));
    });
    if (o.ouster_metadata.empty()) {
      each(o.lidar_hz, [&](const ros::Time& s, double) {
        bag.write("/ouster/points", s, MakeScan(o, s, rng));
      });
    } else {
      std_msgs::String metadata;
      metadata.data = o.ouster_metadata;
      bag.write("/ouster/metadata", start, metadata);
      const absl::StatusOr<fusion::OusterSensorInfo> sensor =
          fusion::ParseOusterMetadata(kTestOusterMetadata);
      if (!sensor.ok()) throw std::runtime_error(std::string(sensor.status().message()));
      int frame = 0;
      each(o.lidar_hz, [&](const ros::Time& s, double) {
        for (int first = 0; first < 16; first += 4) {
          ouster_ros::PacketMsg packet;
          packet.buf = fusion::testing::EncodePacket(
              *sensor, frame, first, [&](int, int) { return 1000u + 8u * (rng.Next() % 500); },
              static_cast<uint64_t>(s.toNSec()), 6'250'000);
          bag.write("/ouster/lidar_packets", s + ros::Duration(0.00625 * (first + 3)), packet);
        }
        ++frame;
      });
    }
    bag.close();
  }
  return static_cast<int64_t>(std::filesystem::file_size(path));
}

TestBagOptions OptionsForSize(int64_t min_bytes, uint32_t seed) {
  TestBagOptions o;
  o.seed = seed;
  const int scans = static_cast<int>(o.duration_s * o.lidar_hz);
  const int64_t per_scan = min_bytes / scans + 1;
  o.points_per_scan = static_cast<int>(per_scan / 16 + 1);
  return o;
}

void WriteGarbageFile(const std::string& path, int64_t size, uint32_t seed) {
  Lcg rng(seed);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  std::vector<char> block(4096);
  for (int64_t written = 0; written < size;) {
    for (auto& c : block) c = static_cast<char>(rng.Next() >> 24);
    const int64_t n = std::min<int64_t>(static_cast<int64_t>(block.size()), size - written);
    out.write(block.data(), static_cast<std::streamsize>(n));
    written += n;
  }
  if (!out) throw std::runtime_error("cannot write " + path);
}

void WriteTruncatedCopy(const std::string& source, const std::string& path, double keep_fraction) {
  const auto size = std::filesystem::file_size(source);
  const auto keep = static_cast<std::streamsize>(static_cast<double>(size) * keep_fraction);
  std::ifstream in(source, std::ios::binary);
  std::vector<char> bytes(static_cast<size_t>(keep));
  in.read(bytes.data(), keep);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), keep);
  if (!in || !out) throw std::runtime_error("cannot copy " + source + " to " + path);
}

}  // namespace orchard::integration
