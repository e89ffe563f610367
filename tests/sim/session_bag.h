#pragma once

#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "fusion/ouster_packets.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"
#include "gps_model.h"
#include "imu_model.h"
#include "lidar_scan.h"

namespace rosbag {
class Bag;
}

namespace orchard::sim {

struct StaticTransform {
  std::string parent;
  std::string child;
  geometry::Pose parent_from_child;
};

// A ROS1 bag (LZ4 chunks) with the rig's topics; times are absolute seconds since the epoch.
class SessionBag {
 public:
  SessionBag();
  ~SessionBag();
  absl::Status Open(const std::string& path);
  void Close();

  void WriteStaticTransforms(double time, const std::vector<StaticTransform>& transforms);
  void WriteScan(double time, const LidarScan& scan);
  // The scan as the sensor sends it: one ouster_ros/PacketMsg per 16 columns on
  // /ouster/lidar_packets, recorded when its last column is measured (`time` is column 0's).
  void WritePackets(double time, double period_s, int frame_id, const LidarScan& scan,
                    const fusion::OusterSensorInfo& sensor);
  void WriteImu(double time, const ImuSample& sample);
  // The same sample as the Ouster sends it: a LEGACY IMU packet on /ouster/imu_packets (the
  // simulator's IMU is the sensor's: identity imu_to_sensor_transform).
  void WriteImuPacket(double time, const ImuSample& sample);
  void WriteImage(double time, const cv::Mat& rgb, bool bayer);
  void WriteCameraInfo(double time, const geometry::CameraModel& camera);
  void WriteMasks(double time, const cv::Mat& labels);
  void WriteOdometry(double time, const geometry::Pose& odom_from_body,
                     const Eigen::Vector3d& velocity_body,
                     const Eigen::Vector3d& angular_velocity_body);
  void WriteGps(double time, const GpsFix& fix);
  void WriteMetadata(double time, const std::string& json);

 private:
  std::unique_ptr<rosbag::Bag> bag_;
  uint32_t seq_ = 0;
};

}  // namespace orchard::sim
