#include "session_bag.h"

#include <geometry_msgs/TransformStamped.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <cstring>

#include "absl/strings/str_cat.h"
#include "server/bag/ouster_messages.h"
#include "tests/sim/ouster_packet_encoder.h"

namespace orchard::sim {
namespace {

ros::Time Stamp(double time) {
  ros::Time stamp;
  stamp.sec = static_cast<uint32_t>(std::floor(time));
  stamp.nsec = static_cast<uint32_t>(std::lround((time - std::floor(time)) * 1e9));
  if (stamp.nsec >= 1000000000u) {
    stamp.sec += 1;
    stamp.nsec -= 1000000000u;
  }
  return stamp;
}

std_msgs::Header Header(double time, const std::string& frame, uint32_t seq) {
  std_msgs::Header header;
  header.seq = seq;
  header.stamp = Stamp(time);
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

geometry_msgs::Quaternion ToQuaternion(const Eigen::Matrix3d& rotation) {
  const Eigen::Quaterniond q(rotation);
  geometry_msgs::Quaternion out;
  out.x = q.x();
  out.y = q.y();
  out.z = q.z();
  out.w = q.w();
  return out;
}

}  // namespace

SessionBag::SessionBag() : bag_(std::make_unique<rosbag::Bag>()) {}
SessionBag::~SessionBag() { Close(); }

absl::Status SessionBag::Open(const std::string& path) {
  try {
    bag_->open(path, rosbag::bagmode::Write);
    bag_->setCompression(rosbag::compression::LZ4);
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("cannot write bag ", path, ": ", e.what()));
  }
  return absl::OkStatus();
}

void SessionBag::Close() {
  if (bag_ && bag_->isOpen()) bag_->close();
}

void SessionBag::WriteStaticTransforms(double time,
                                       const std::vector<StaticTransform>& transforms) {
  tf2_msgs::TFMessage message;
  for (const StaticTransform& t : transforms) {
    geometry_msgs::TransformStamped stamped;
    stamped.header = Header(time, t.parent, 0);
    stamped.child_frame_id = t.child;
    stamped.transform.translation.x = t.parent_from_child.translation().x();
    stamped.transform.translation.y = t.parent_from_child.translation().y();
    stamped.transform.translation.z = t.parent_from_child.translation().z();
    stamped.transform.rotation = ToQuaternion(t.parent_from_child.linear());
    message.transforms.push_back(stamped);
  }
  bag_->write("/tf_static", Stamp(time), message);
}

void SessionBag::WriteScan(double time, const LidarScan& scan) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header = Header(time, "os_sensor", seq_++);
  cloud.height = static_cast<uint32_t>(scan.rows);
  cloud.width = static_cast<uint32_t>(scan.columns);
  using sensor_msgs::PointField;
  cloud.fields = {
      Field("x", 0, PointField::FLOAT32),    Field("y", 4, PointField::FLOAT32),
      Field("z", 8, PointField::FLOAT32),    Field("intensity", 16, PointField::FLOAT32),
      Field("t", 20, PointField::UINT32),    Field("reflectivity", 24, PointField::UINT16),
      Field("ring", 26, PointField::UINT16), Field("ambient", 28, PointField::UINT16),
      Field("range", 32, PointField::UINT32)};
  cloud.is_bigendian = false;
  cloud.point_step = sizeof(OusterPoint);
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.is_dense = false;
  cloud.data.resize(scan.points.size() * sizeof(OusterPoint));
  std::memcpy(cloud.data.data(), scan.points.data(), cloud.data.size());
  bag_->write("/ouster/points", Stamp(time), cloud);
}

void SessionBag::WritePackets(double time, double period_s, int frame_id, const LidarScan& scan,
                              const fusion::OusterSensorInfo& sensor) {
  const int columns = scan.columns, per_packet = sensor.columns_per_packet;
  const uint64_t t0_ns = static_cast<uint64_t>(std::llround(time * 1e9));
  const uint64_t column_ns = static_cast<uint64_t>(std::llround(period_s * 1e9 / columns));
  const auto range = [&](int column, int row) {
    return scan.points[static_cast<size_t>(row) * columns + column].range;
  };
  for (int first = 0; first < columns; first += per_packet) {
    ouster_ros::PacketMsg packet;
    packet.buf =
        fusion::testing::EncodePacket(sensor, frame_id & 0xffff, first, range, t0_ns, column_ns);
    const double received = time + period_s * (first + per_packet - 1) / columns;
    bag_->write("/ouster/lidar_packets", Stamp(received), packet);
  }
}

void SessionBag::WriteImu(double time, const ImuSample& sample) {
  sensor_msgs::Imu imu;
  imu.header = Header(time, "os_imu", seq_++);
  imu.orientation_covariance[0] = -1.0;  // no orientation, as the Ouster IMU
  imu.angular_velocity.x = sample.angular_velocity.x();
  imu.angular_velocity.y = sample.angular_velocity.y();
  imu.angular_velocity.z = sample.angular_velocity.z();
  imu.linear_acceleration.x = sample.linear_acceleration.x();
  imu.linear_acceleration.y = sample.linear_acceleration.y();
  imu.linear_acceleration.z = sample.linear_acceleration.z();
  bag_->write("/ouster/imu", Stamp(time), imu);
}

void SessionBag::WriteImuPacket(double time, const ImuSample& sample) {
  constexpr double kStandardGravity = 9.80665;
  constexpr double kDegPerRad = 180.0 / M_PI;
  const uint64_t ns = static_cast<uint64_t>(std::llround(time * 1e9));
  ouster_ros::PacketMsg packet;
  packet.buf =
      fusion::testing::EncodeImuPacket(ns, ns, ns, sample.linear_acceleration / kStandardGravity,
                                       sample.angular_velocity * kDegPerRad);
  bag_->write("/ouster/imu_packets", Stamp(time), packet);
}

void SessionBag::WriteImage(double time, const cv::Mat& rgb, bool bayer) {
  sensor_msgs::Image image;
  image.header = Header(time, "camera", seq_++);
  image.height = static_cast<uint32_t>(rgb.rows);
  image.width = static_cast<uint32_t>(rgb.cols);
  image.is_bigendian = 0;
  if (bayer) {
    image.encoding = "bayer_bggr8";
    image.step = image.width;
    image.data.resize(static_cast<size_t>(image.step) * image.height);
    for (int y = 0; y < rgb.rows; ++y) {
      const auto* row = rgb.ptr<cv::Vec3b>(y);
      for (int x = 0; x < rgb.cols; ++x) {
        // B G / G R
        const int channel = (y % 2 == 0) ? (x % 2 == 0 ? 2 : 1) : (x % 2 == 0 ? 1 : 0);
        image.data[static_cast<size_t>(y) * image.step + x] = row[x][channel];
      }
    }
  } else {
    image.encoding = "rgb8";
    image.step = image.width * 3;
    image.data.resize(static_cast<size_t>(image.step) * image.height);
    for (int y = 0; y < rgb.rows; ++y) {
      std::memcpy(image.data.data() + static_cast<size_t>(y) * image.step, rgb.ptr(y), image.step);
    }
  }
  bag_->write("/spinnaker/image_raw", Stamp(time), image);
}

void SessionBag::WriteCameraInfo(double time, const geometry::CameraModel& camera) {
  sensor_msgs::CameraInfo info;
  info.header = Header(time, "camera", seq_++);
  info.width = static_cast<uint32_t>(camera.width);
  info.height = static_cast<uint32_t>(camera.height);
  info.distortion_model = "plumb_bob";
  info.D = {camera.k1, camera.k2, camera.p1, camera.p2, 0.0};
  info.K = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
  bag_->write("/spinnaker/camera_info", Stamp(time), info);
}

void SessionBag::WriteMasks(double time, const cv::Mat& labels) {
  sensor_msgs::Image image;
  image.header = Header(time, "camera", seq_++);
  image.height = static_cast<uint32_t>(labels.rows);
  image.width = static_cast<uint32_t>(labels.cols);
  image.encoding = "mono16";
  image.is_bigendian = 0;
  image.step = image.width * 2;
  image.data.resize(static_cast<size_t>(image.step) * image.height);
  for (int y = 0; y < labels.rows; ++y) {
    std::memcpy(image.data.data() + static_cast<size_t>(y) * image.step, labels.ptr(y), image.step);
  }
  bag_->write("/fruit_masks", Stamp(time), image);
}

void SessionBag::WriteOdometry(double time, const geometry::Pose& odom_from_body,
                               const Eigen::Vector3d& velocity_body,
                               const Eigen::Vector3d& angular_velocity_body) {
  nav_msgs::Odometry odometry;
  odometry.header = Header(time, "camera_init", seq_++);
  odometry.child_frame_id = "body";
  odometry.pose.pose.position.x = odom_from_body.translation().x();
  odometry.pose.pose.position.y = odom_from_body.translation().y();
  odometry.pose.pose.position.z = odom_from_body.translation().z();
  odometry.pose.pose.orientation = ToQuaternion(odom_from_body.linear());
  odometry.twist.twist.linear.x = velocity_body.x();
  odometry.twist.twist.linear.y = velocity_body.y();
  odometry.twist.twist.linear.z = velocity_body.z();
  odometry.twist.twist.angular.x = angular_velocity_body.x();
  odometry.twist.twist.angular.y = angular_velocity_body.y();
  odometry.twist.twist.angular.z = angular_velocity_body.z();
  bag_->write("/Odometry", Stamp(time), odometry);
}

void SessionBag::WriteGps(double time, const GpsFix& fix) {
  sensor_msgs::NavSatFix message;
  message.header = Header(time, "gps", seq_++);
  message.status.status = sensor_msgs::NavSatStatus::STATUS_FIX;
  message.status.service = sensor_msgs::NavSatStatus::SERVICE_GPS;
  message.latitude = fix.latitude_deg;
  message.longitude = fix.longitude_deg;
  message.altitude = fix.altitude_m;
  const double h = fix.sigma_horizontal_m * fix.sigma_horizontal_m;
  const double v = fix.sigma_vertical_m * fix.sigma_vertical_m;
  message.position_covariance = {h, 0, 0, 0, h, 0, 0, 0, v};
  message.position_covariance_type = sensor_msgs::NavSatFix::COVARIANCE_TYPE_DIAGONAL_KNOWN;
  bag_->write("/gps/fix", Stamp(time), message);
}

void SessionBag::WriteMetadata(double time, const std::string& json) {
  std_msgs::String message;
  message.data = json;
  bag_->write("/ouster/metadata", Stamp(time), message);
}

}  // namespace orchard::sim
