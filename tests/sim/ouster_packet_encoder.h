#pragma once

// Test and simulator helper: lidar packets laid out as the Ouster firmware 2.x manual gives them,
// for the decoder's tests (the reverse of fusion/ouster_packets.cc, written from the manual's
// tables).

#include <Eigen/Core>
#include <cstdint>
#include <cstring>
#include <functional>
#include <vector>

#include "fusion/ouster_packets.h"

namespace orchard::fusion::testing {

// A 4-beam, 16-column Ouster at 10 Hz in the low-data profile, 4 columns to a packet; beams 10,
// 0, -10 and -20 deg up, no beam origin offset, the lidar frame as the sensor frame.
inline constexpr char kSmallSensorMetadata[] = R"({
  "lidar_mode": "16x10",
  "data_format": {"columns_per_frame": 16, "columns_per_packet": 4, "pixels_per_column": 4,
                  "udp_profile_lidar": "RNG15_RFL8_NIR8"},
  "beam_altitude_angles": [10, 0, -10, -20], "beam_azimuth_angles": [0, 0, 0, 0],
  "lidar_origin_to_beam_origin_mm": 0,
  "lidar_to_sensor_transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})";

inline void Put(std::vector<uint8_t>& out, size_t at, uint64_t value, int bytes) {
  for (int i = 0; i < bytes; ++i) out[at + i] = static_cast<uint8_t>(value >> (8 * i));
}

// Columns first_column .. first_column + columns_per_packet - 1 of frame `frame_id`; the range of
// (column, row) in mm from `range`, column timestamps `t0_ns + column * column_ns`. Columns
// listed in `invalid` get a cleared status. Other pixel fields are filled with 0xff so a decoder
// that reads past the range bits sees them.
inline std::vector<uint8_t> EncodePacket(const OusterSensorInfo& info, int frame_id,
                                         int first_column,
                                         const std::function<uint32_t(int, int)>& range,
                                         uint64_t t0_ns, uint64_t column_ns,
                                         const std::vector<int>& invalid = {}) {
  std::vector<uint8_t> out(info.PacketBytes(), 0);
  const bool legacy = info.profile == OusterProfile::kLegacy;
  size_t at = 0;
  if (!legacy) {
    Put(out, 0, 1, 2);  // packet type: lidar
    Put(out, 2, frame_id, 2);
    at = 32;
  }
  for (int c = 0; c < info.columns_per_packet; ++c, at += info.ColumnBytes()) {
    const int column = first_column + c;
    bool valid = true;
    for (int i : invalid) valid = valid && i != column;
    Put(out, at, t0_ns + column * column_ns, 8);
    Put(out, at + 8, column, 2);
    if (legacy) {
      Put(out, at + 10, frame_id, 2);
      Put(out, at + 12, column * 44, 4);  // encoder count
      Put(out, at + info.ColumnBytes() - 4, valid ? 0xffffffffu : 0u, 4);
    } else {
      Put(out, at + 10, valid ? 1 : 0, 2);
    }
    const size_t pixels = at + (legacy ? 16 : 12);
    for (int p = 0; p < info.pixels_per_column; ++p) {
      const size_t px = pixels + p * info.BytesPerPixel();
      const uint32_t r = range(column, p);
      switch (info.profile) {
        case OusterProfile::kLegacy:
          Put(out, px, 0xfff00000u | r, 4);  // 20 bits of range; flags and reserved above
          Put(out, px + 4, 0xffffffffu, 4);
          Put(out, px + 8, 0xffffffffu, 4);
          break;
        case OusterProfile::kSingleReturn:
          Put(out, px, 0xfff80000u | r, 4);  // 19 bits of range
          Put(out, px + 4, 0xffffffffu, 4);
          Put(out, px + 8, 0xffffffffu, 4);
          break;
        case OusterProfile::kLowData:
          Put(out, px, 0x8000u | (r >> 3), 2);  // 15 bits of 8 mm; the flag bit above
          Put(out, px + 2, 0xffff, 2);
          break;
      }
    }
  }
  return out;
}

// An IMU packet of the LEGACY IMU profile (the manual's table): three stamps, then the
// accelerometer (g) and the gyro (deg/s) as little-endian floats.
inline std::vector<uint8_t> EncodeImuPacket(uint64_t system_ns, uint64_t accel_ns, uint64_t gyro_ns,
                                            const Eigen::Vector3d& accel_g,
                                            const Eigen::Vector3d& gyro_dps) {
  std::vector<uint8_t> out(kOusterImuPacketBytes, 0);
  Put(out, 0, system_ns, 8);
  Put(out, 8, accel_ns, 8);
  Put(out, 16, gyro_ns, 8);
  auto put_float = [&out](size_t at, double v) {
    const float f = static_cast<float>(v);
    uint32_t bits = 0;
    std::memcpy(&bits, &f, sizeof bits);
    Put(out, at, bits, 4);
  };
  for (int i = 0; i < 3; ++i) {
    put_float(24 + 4 * i, accel_g[i]);
    put_float(36 + 4 * i, gyro_dps[i]);
  }
  return out;
}

}  // namespace orchard::fusion::testing
