#pragma once

// Raw Ouster LiDAR packets (what ouster_ros records as ouster_ros/PacketMsg on
// .../lidar_packets, with the sensor metadata JSON on .../metadata) into LidarScans, for bags
// that carry no PointCloud2. The layouts are those of the Ouster firmware 2.x manual: LEGACY
// (16-byte column header, 12-byte pixels, a status word after each column) and the packet-header
// profiles RNG19_RFL8_SIG16_NIR16 (12-byte pixels) and RNG15_RFL8_NIR8 (4-byte pixels, range in
// 8 mm steps), each with a 32-byte packet header and footer and a 12-byte column header.
// Points follow the firmware's beam model: a pixel of range r (mm) in column m of a W-column
// frame, beam i, lies at (r - n) d + n e in the lidar frame, where e = (cos t, sin t, 0) with the
// encoder angle t = 2 pi (1 - m / W), d the beam's direction at t minus its azimuth offset and
// up its altitude angle, and n the lidar-origin-to-beam-origin distance; then
// lidar_to_sensor_transform takes them to the sensor frame (os_sensor, where ouster_ros
// publishes its clouds), in metres.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/sensor_data.h"

namespace orchard::fusion {

enum class OusterProfile {
  kLegacy,
  kSingleReturn,  // RNG19_RFL8_SIG16_NIR16
  kLowData,       // RNG15_RFL8_NIR8
};

struct OusterSensorInfo {
  std::string lidar_mode;  // "1024x10"
  OusterProfile profile = OusterProfile::kLegacy;
  int columns_per_frame = 0;
  int columns_per_packet = 16;
  int pixels_per_column = 0;
  std::vector<double> beam_altitude_deg;  // per pixel row, up positive
  std::vector<double> beam_azimuth_deg;   // per pixel row
  double beam_origin_mm = 0.0;            // lidar_origin_to_beam_origin_mm
  // Beam origin offsets along x and z of the lidar frame (beam_to_lidar_transform; firmware
  // without it: beam_origin_mm and 0).
  double beam_offset_x_mm = 0.0;
  double beam_offset_z_mm = 0.0;
  Eigen::Matrix4d lidar_to_sensor_mm = Eigen::Matrix4d::Identity();
  // The IMU (imu_to_sensor_transform; identity when the metadata has none) and its packets'
  // profile (udp_profile_imu; only LEGACY packets are decoded).
  Eigen::Matrix4d imu_to_sensor_mm = Eigen::Matrix4d::Identity();
  std::string imu_profile = "LEGACY";

  int BytesPerPixel() const;
  int ColumnBytes() const;
  int PacketBytes() const;
  absl::Status Validate() const;
};

// The metadata JSON of ouster_ros / the Ouster SDK: the flat firmware 2.x layout (beam angles,
// data_format, lidar_mode at the top) or the nested one (beam_intrinsics, lidar_intrinsics,
// lidar_data_format, config_params). InvalidArgument naming the missing or bad field.
absl::StatusOr<OusterSensorInfo> ParseOusterMetadata(std::string_view json);

// One IMU packet of the LEGACY IMU profile (48 bytes, little endian): three sensor-clock
// stamps, then the accelerometer (g) and the gyro (deg/s) as floats, here in SI units, in the
// IMU's frame.
struct OusterImuPacket {
  uint64_t system_ns = 0;
  uint64_t accel_ns = 0;
  uint64_t gyro_ns = 0;
  Eigen::Vector3d acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_rps = Eigen::Vector3d::Zero();
};
inline constexpr size_t kOusterImuPacketBytes = 48;

// DataLoss when `size` is not 48 bytes or a reading is not finite.
absl::StatusOr<OusterImuPacket> DecodeOusterImuPacket(const uint8_t* data, size_t size);

// One column of a lidar packet.
struct OusterColumn {
  uint64_t timestamp_ns = 0;       // sensor clock
  int measurement_id = 0;          // 0 .. columns_per_frame - 1
  bool valid = false;              // the column's status bit
  std::vector<uint32_t> range_mm;  // per pixel row; 0: no return
};

struct OusterPacket {
  int frame_id = 0;
  std::vector<OusterColumn> columns;
};

// DataLoss when `size` is not the profile's packet size; InvalidArgument for a measurement id
// outside the frame.
absl::StatusOr<OusterPacket> DecodeOusterPacket(const OusterSensorInfo& info, const uint8_t* data,
                                                size_t size);

// A column's header in a packet, and where its pixels begin.
struct OusterColumnHeader {
  uint64_t timestamp_ns = 0;
  int measurement_id = 0;
  bool valid = false;
  const uint8_t* pixels = nullptr;
};

// Gathers the packets of one frame (one rotation) and turns them into a scan. Points are in the
// sensor frame, in metres, with their column's time after the frame's first column; pixels
// without a return are dropped.
class OusterScanBuilder {
 public:
  // `info` must be valid (Validate()).
  explicit OusterScanBuilder(OusterSensorInfo info);

  // Adds one packet received at `stamp_s` (the bag's time of its message). When it starts
  // another frame, the frame before is returned (stamp_s: the receipt time of its first packet,
  // less the time its first column spent before that packet's last column).
  absl::StatusOr<std::optional<LidarScan>> Add(const uint8_t* data, size_t size, double stamp_s);
  // The frame being gathered, if any (at the end of the stream).
  std::optional<LidarScan> Flush();

  // Columns seen twice in one frame so far (the later one is kept).
  uint64_t duplicate_columns() const { return duplicate_columns_; }

 private:
  LidarScan Build();

  OusterSensorInfo info_;
  std::vector<Eigen::Vector3f> direction_m_;  // per (column, row), sensor frame
  std::vector<Eigen::Vector3f> offset_m_;     // per (column, row), sensor frame, metres
  std::optional<int> frame_id_;
  double frame_stamp_s_ = 0.0;
  std::vector<uint32_t> ranges_mm_;  // the frame being gathered, per (column, row)
  std::vector<uint64_t> timestamps_ns_;
  std::vector<uint8_t> seen_;
  std::vector<OusterColumnHeader> headers_;  // scratch
  uint64_t duplicate_columns_ = 0;
};

}  // namespace orchard::fusion
