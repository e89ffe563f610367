#include "fusion/ouster_packets.h"

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "tests/sim/ouster_packet_encoder.h"

namespace orchard::fusion {
namespace {

using ::orchard::fusion::testing::EncodePacket;
using ::testing::HasSubstr;

constexpr double kDeg = M_PI / 180.0;

// A 4-beam sensor of 16 columns, 4 to a packet: beams at altitude 0, 30, 0, -20 deg and azimuth
// offsets 0, 0, 10, 0 deg, no beam origin offset, the lidar frame as the sensor frame.
OusterSensorInfo SmallSensor(OusterProfile profile) {
  OusterSensorInfo info;
  info.lidar_mode = "16x10";
  info.profile = profile;
  info.columns_per_frame = 16;
  info.columns_per_packet = 4;
  info.pixels_per_column = 4;
  info.beam_altitude_deg = {0.0, 30.0, 0.0, -20.0};
  info.beam_azimuth_deg = {0.0, 0.0, 10.0, 0.0};
  return info;
}

// The firmware manual's formula, written out for one pixel (lidar frame, mm).
Eigen::Vector3d ManualPoint(double r, int column, int columns, double altitude_deg,
                            double azimuth_deg, double n) {
  const double encoder = 2.0 * M_PI * (1.0 - static_cast<double>(column) / columns);
  const double az = -azimuth_deg * kDeg, alt = altitude_deg * kDeg;
  return {(r - n) * std::cos(encoder + az) * std::cos(alt) + n * std::cos(encoder),
          (r - n) * std::sin(encoder + az) * std::cos(alt) + n * std::sin(encoder),
          (r - n) * std::sin(alt)};
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

class OusterProfileTest : public ::testing::TestWithParam<OusterProfile> {};

TEST_P(OusterProfileTest, DecodesRangesIdsAndStatusOfEachColumn) {
  const OusterSensorInfo info = SmallSensor(GetParam());
  ASSERT_TRUE(info.Validate().ok());
  const auto range = [](int column, int row) { return 1000u + 80u * column + 8u * row; };
  const std::vector<uint8_t> bytes = EncodePacket(info, 7, 4, range, 5'000'000'000, 6'250'000, {6});
  absl::StatusOr<OusterPacket> packet = DecodeOusterPacket(info, bytes.data(), bytes.size());
  ASSERT_TRUE(packet.ok()) << packet.status();
  EXPECT_EQ(packet->frame_id, 7);
  ASSERT_EQ(packet->columns.size(), 4u);
  for (int c = 0; c < 4; ++c) {
    const OusterColumn& column = packet->columns[c];
    EXPECT_EQ(column.measurement_id, 4 + c);
    EXPECT_EQ(column.timestamp_ns, 5'000'000'000u + (4 + c) * 6'250'000u);
    EXPECT_EQ(column.valid, 4 + c != 6);
    for (int p = 0; p < 4; ++p) {
      EXPECT_EQ(column.range_mm[p], column.valid ? range(4 + c, p) : 0u) << c << " " << p;
    }
  }
}

TEST_P(OusterProfileTest, PacketsOfAnotherSizeOrFrameAreRefused) {
  const OusterSensorInfo info = SmallSensor(GetParam());
  std::vector<uint8_t> bytes = EncodePacket(
      info, 1, 0, [](int, int) { return 1000u; }, 0, 1);
  bytes.pop_back();
  absl::StatusOr<OusterPacket> packet = DecodeOusterPacket(info, bytes.data(), bytes.size());
  EXPECT_TRUE(absl::IsDataLoss(packet.status())) << packet.status();
  EXPECT_THAT(packet.status().message(), HasSubstr("expected"));

  const std::vector<uint8_t> beyond = EncodePacket(
      info, 1, 14, [](int, int) { return 1000u; }, 0, 1);  // columns 14 .. 17 of 16
  packet = DecodeOusterPacket(info, beyond.data(), beyond.size());
  EXPECT_TRUE(absl::IsInvalidArgument(packet.status())) << packet.status();
  EXPECT_THAT(packet.status().message(), HasSubstr("measurement id 16"));
}

TEST_P(OusterProfileTest, AFrameBecomesAScanWhenTheNextBegins) {
  OusterSensorInfo info = SmallSensor(GetParam());
  OusterScanBuilder builder(info);
  // Ranges are multiples of 8 mm, so the low-data profile keeps them exactly.
  const auto range = [](int column, int row) {
    return row == 3 && column % 2 == 1 ? 0u : 2000u + 8u * column;
  };
  const uint64_t column_ns = 6'250'000;  // 16 columns in 0.1 s
  for (int first = 0; first < 16; first += 4) {
    const std::vector<uint8_t> bytes = EncodePacket(info, 3, first, range, 1'000'000, column_ns);
    const double received = 100.0 + 1e-9 * column_ns * (first + 3);
    absl::StatusOr<std::optional<LidarScan>> done =
        builder.Add(bytes.data(), bytes.size(), received);
    ASSERT_TRUE(done.ok()) << done.status();
    EXPECT_FALSE(done->has_value());
  }
  const std::vector<uint8_t> next = EncodePacket(info, 4, 0, range, 2'000'000, column_ns);
  absl::StatusOr<std::optional<LidarScan>> done = builder.Add(next.data(), next.size(), 100.2);
  ASSERT_TRUE(done.ok()) << done.status();
  ASSERT_TRUE(done->has_value());
  const LidarScan& scan = **done;
  // The first packet came in when its last column was measured: the scan began 3 columns before.
  EXPECT_NEAR(scan.stamp_s, 100.0, 1e-9);
  ASSERT_EQ(scan.points.size(), 16u * 4 - 8);  // beam 3 has no return in odd columns
  ASSERT_EQ(scan.time_offset_s.size(), scan.points.size());
  size_t i = 0;
  for (int column = 0; column < 16; ++column) {
    for (int row = 0; row < 4; ++row) {
      if (range(column, row) == 0) continue;
      const Eigen::Vector3d expected =
          1e-3 * ManualPoint(range(column, row), column, 16, info.beam_altitude_deg[row],
                             info.beam_azimuth_deg[row], 0.0);
      EXPECT_TRUE(scan.points[i].cast<double>().isApprox(expected, 1e-6))
          << column << " " << row << ": " << scan.points[i].transpose() << " vs "
          << expected.transpose();
      EXPECT_NEAR(scan.time_offset_s[i], 1e-9 * column_ns * column, 1e-7);
      ++i;
    }
  }
  const std::optional<LidarScan> last = builder.Flush();
  ASSERT_TRUE(last.has_value());
  EXPECT_EQ(last->points.size(), 4u * 4 - 2);  // the one packet of frame 4
  EXPECT_FALSE(builder.Flush().has_value());
}

INSTANTIATE_TEST_SUITE_P(Profiles, OusterProfileTest,
                         ::testing::Values(OusterProfile::kLegacy, OusterProfile::kSingleReturn,
                                           OusterProfile::kLowData));

TEST(OusterScanBuilderTest, PointsAtHandComputedPlaces) {
  OusterSensorInfo info = SmallSensor(OusterProfile::kLegacy);
  OusterScanBuilder builder(info);
  const auto range = [](int column, int row) { return column % 4 == 0 ? 2000u : 0u; };
  for (int first = 0; first < 16; first += 4) {
    const std::vector<uint8_t> bytes = EncodePacket(info, 0, first, range, 0, 6'250'000);
    ASSERT_TRUE(builder.Add(bytes.data(), bytes.size(), 1.0).ok());
  }
  const std::optional<LidarScan> scan = builder.Flush();
  ASSERT_TRUE(scan.has_value());
  ASSERT_EQ(scan->points.size(), 16u);  // columns 0, 4, 8, 12, 4 beams each
  const auto at = [&](int k, int row) { return scan->points[4 * k + row].cast<double>(); };
  // Column 0 looks along +x; column 4 of 16 (encoder angle 270 deg) along -y; column 8 along -x.
  EXPECT_TRUE(at(0, 0).isApprox(Eigen::Vector3d(2.0, 0.0, 0.0), 1e-6)) << at(0, 0).transpose();
  EXPECT_TRUE(at(1, 0).isApprox(Eigen::Vector3d(0.0, -2.0, 0.0), 1e-6)) << at(1, 0).transpose();
  EXPECT_TRUE(at(2, 0).isApprox(Eigen::Vector3d(-2.0, 0.0, 0.0), 1e-6)) << at(2, 0).transpose();
  // 30 deg up; 10 deg azimuth offset turns clockwise seen from above; 20 deg down.
  EXPECT_TRUE(at(0, 1).isApprox(Eigen::Vector3d(std::sqrt(3.0), 0.0, 1.0), 1e-6));
  EXPECT_TRUE(at(0, 2).isApprox(
      Eigen::Vector3d(2.0 * std::cos(10 * kDeg), -2.0 * std::sin(10 * kDeg), 0.0), 1e-6));
  EXPECT_TRUE(at(0, 3).isApprox(
      Eigen::Vector3d(2.0 * std::cos(20 * kDeg), 0.0, -2.0 * std::sin(20 * kDeg)), 1e-6));
}

TEST(OusterScanBuilderTest, BeamOriginAndSensorTransform) {
  OusterSensorInfo info = SmallSensor(OusterProfile::kLegacy);
  info.beam_origin_mm = info.beam_offset_x_mm = 27.67;
  info.lidar_to_sensor_mm << -1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1;
  OusterScanBuilder builder(info);
  const auto range = [](int column, int row) { return 1500u + 16u * column + 8u * row; };
  for (int first = 0; first < 16; first += 4) {
    const std::vector<uint8_t> bytes = EncodePacket(info, 0, first, range, 0, 6'250'000);
    ASSERT_TRUE(builder.Add(bytes.data(), bytes.size(), 1.0).ok());
  }
  const std::optional<LidarScan> scan = builder.Flush();
  ASSERT_TRUE(scan.has_value());
  ASSERT_EQ(scan->points.size(), 64u);
  for (int column = 0; column < 16; ++column) {
    for (int row = 0; row < 4; ++row) {
      const Eigen::Vector3d lidar =
          ManualPoint(range(column, row), column, 16, info.beam_altitude_deg[row],
                      info.beam_azimuth_deg[row], 27.67);
      const Eigen::Vector3d sensor(-lidar.x(), -lidar.y(), lidar.z() + 36.18);
      const Eigen::Vector3d got = scan->points[4 * column + row].cast<double>();
      EXPECT_LT((got - 1e-3 * sensor).norm(), 1e-6) << column << " " << row;
      // The beam leaves 27.67 mm from the axis: the point lies r - n beyond the beam origin.
      const Eigen::Vector3d origin_l =
          27.67 * Eigen::Vector3d(std::cos(2 * M_PI * (1.0 - column / 16.0)),
                                  std::sin(2 * M_PI * (1.0 - column / 16.0)), 0.0);
      EXPECT_NEAR((lidar - origin_l).norm(), range(column, row) - 27.67, 1e-6);
    }
  }
}

TEST(OusterScanBuilderTest, ColumnTimesFallBackToTheRotationWhenTheClockRunsBackwards) {
  const OusterSensorInfo info = SmallSensor(OusterProfile::kLowData);
  OusterScanBuilder builder(info);
  const auto range = [](int, int) { return 4000u; };
  for (int first = 12; first >= 0; first -= 4) {  // later columns carry earlier stamps
    const std::vector<uint8_t> bytes =
        EncodePacket(info, 2, first, range, 9'000'000'000 - 1'000'000ull * first, 0);
    ASSERT_TRUE(builder.Add(bytes.data(), bytes.size(), 5.0).ok());
  }
  const std::optional<LidarScan> scan = builder.Flush();
  ASSERT_TRUE(scan.has_value());
  ASSERT_EQ(scan->points.size(), 64u);
  EXPECT_NEAR(scan->time_offset_s.front(), 0.0, 1e-9);
  EXPECT_NEAR(scan->time_offset_s.back(), 0.1 * 15 / 16, 1e-6);  // 16x10: 0.1 s a rotation
  EXPECT_EQ(builder.duplicate_columns(), 0u);
}

TEST(OusterMetadataTest, ReadsTheSharedSensorFiles) {
  const std::string dir = std::string(ORCHARD_SHARED_DIR) + "/data";
  absl::StatusOr<OusterSensorInfo> pcap =
      ParseOusterMetadata(ReadText(dir + "/ouster/OS-0-128-U1_v2.3.0_1024x10.json"));
  ASSERT_TRUE(pcap.ok()) << pcap.status();
  EXPECT_EQ(pcap->profile, OusterProfile::kLowData);
  EXPECT_EQ(pcap->lidar_mode, "1024x10");
  EXPECT_EQ(pcap->columns_per_frame, 1024);
  EXPECT_EQ(pcap->columns_per_packet, 16);
  EXPECT_EQ(pcap->pixels_per_column, 128);
  EXPECT_DOUBLE_EQ(pcap->beam_altitude_deg.front(), 45.75);
  EXPECT_DOUBLE_EQ(pcap->beam_azimuth_deg.front(), 11.24);
  EXPECT_DOUBLE_EQ(pcap->beam_origin_mm, 27.67);
  EXPECT_DOUBLE_EQ(pcap->beam_offset_x_mm, 27.67);
  EXPECT_DOUBLE_EQ(pcap->lidar_to_sensor_mm(0, 0), -1.0);
  EXPECT_DOUBLE_EQ(pcap->lidar_to_sensor_mm(2, 3), 36.18);
  EXPECT_EQ(pcap->PacketBytes(), 32 + 16 * (12 + 128 * 4) + 32);
  EXPECT_EQ(pcap->imu_profile, "LEGACY");
  EXPECT_DOUBLE_EQ(pcap->imu_to_sensor_mm(0, 3), 6.253);
  EXPECT_DOUBLE_EQ(pcap->imu_to_sensor_mm(1, 3), -11.775);

  absl::StatusOr<OusterSensorInfo> rig =
      ParseOusterMetadata(ReadText(dir + "/orchard-rig/ouster_os0_128_2048x10_metadata.json"));
  ASSERT_TRUE(rig.ok()) << rig.status();
  EXPECT_EQ(rig->profile, OusterProfile::kSingleReturn);
  EXPECT_EQ(rig->columns_per_frame, 2048);
  EXPECT_DOUBLE_EQ(rig->beam_offset_x_mm, 27.67);
  EXPECT_DOUBLE_EQ(rig->beam_offset_z_mm, 0.0);
  EXPECT_EQ(rig->PacketBytes(), 32 + 16 * (12 + 128 * 12) + 32);
}

TEST(OusterImuPacketTest, DecodesStampsAndReadingsInSiUnits) {
  const std::vector<uint8_t> bytes =
      testing::EncodeImuPacket(1000000001, 1000000002, 1000000003, Eigen::Vector3d(0.5, -0.25, 1.0),
                               Eigen::Vector3d(90.0, -45.0, 180.0));
  ASSERT_EQ(bytes.size(), 48u);
  // Written out from the manual's table: the gyro's z float at byte 44.
  float gyro_z = 0.0f;
  std::memcpy(&gyro_z, bytes.data() + 44, sizeof gyro_z);
  EXPECT_FLOAT_EQ(gyro_z, 180.0f);
  absl::StatusOr<OusterImuPacket> p = DecodeOusterImuPacket(bytes.data(), bytes.size());
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->system_ns, 1000000001u);
  EXPECT_EQ(p->accel_ns, 1000000002u);
  EXPECT_EQ(p->gyro_ns, 1000000003u);
  EXPECT_NEAR(p->acceleration_mps2.x(), 0.5 * 9.80665, 1e-6);
  EXPECT_NEAR(p->acceleration_mps2.y(), -0.25 * 9.80665, 1e-6);
  EXPECT_NEAR(p->acceleration_mps2.z(), 9.80665, 1e-6);
  EXPECT_NEAR(p->angular_velocity_rps.x(), M_PI / 2, 1e-6);
  EXPECT_NEAR(p->angular_velocity_rps.y(), -M_PI / 4, 1e-6);
  EXPECT_NEAR(p->angular_velocity_rps.z(), M_PI, 1e-6);

  EXPECT_TRUE(absl::IsDataLoss(DecodeOusterImuPacket(bytes.data(), 47).status()));
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_TRUE(absl::IsDataLoss(DecodeOusterImuPacket(longer.data(), longer.size()).status()));
  const std::vector<uint8_t> nan = testing::EncodeImuPacket(
      0, 0, 0, Eigen::Vector3d(std::nan(""), 0, 0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(absl::IsDataLoss(DecodeOusterImuPacket(nan.data(), nan.size()).status()));
}

TEST(OusterMetadataTest, ReadsTheNestedLayout) {
  const std::string json = R"({
    "config_params": {"lidar_mode": "512x10", "udp_profile_lidar": "LEGACY",
                      "udp_profile_imu": "ACCEL32_GYRO32_NMEA"},
    "beam_intrinsics": {"beam_altitude_angles": [1.5, -1.5], "beam_azimuth_angles": [3, -3],
                        "lidar_origin_to_beam_origin_mm": 15.8,
                        "beam_to_lidar_transform": [1,0,0,15.8, 0,1,0,0, 0,0,1,2.0, 0,0,0,1]},
    "lidar_intrinsics": {"lidar_to_sensor_transform": [1,0,0,0, 0,1,0,0, 0,0,1,38.2, 0,0,0,1]},
    "imu_intrinsics": {"imu_to_sensor_transform": [0,-1,0,6.2, 1,0,0,-11.8, 0,0,1,7.6, 0,0,0,1]},
    "lidar_data_format": {"columns_per_frame": 512, "columns_per_packet": 16,
                          "pixels_per_column": 2}})";
  absl::StatusOr<OusterSensorInfo> info = ParseOusterMetadata(json);
  ASSERT_TRUE(info.ok()) << info.status();
  EXPECT_EQ(info->profile, OusterProfile::kLegacy);
  EXPECT_EQ(info->lidar_mode, "512x10");
  EXPECT_EQ(info->columns_per_frame, 512);
  EXPECT_DOUBLE_EQ(info->beam_offset_z_mm, 2.0);
  EXPECT_DOUBLE_EQ(info->lidar_to_sensor_mm(2, 3), 38.2);
  EXPECT_DOUBLE_EQ(info->imu_to_sensor_mm(0, 1), -1.0);
  EXPECT_DOUBLE_EQ(info->imu_to_sensor_mm(1, 3), -11.8);
  EXPECT_EQ(info->imu_profile, "ACCEL32_GYRO32_NMEA");
  EXPECT_EQ(info->PacketBytes(), 16 * (16 + 2 * 12 + 4));
}

TEST(OusterMetadataTest, BadMetadataNamesTheField) {
  const struct {
    std::string json;
    std::string says;
  } cases[] = {
      {"not json", "not a JSON object"},
      {R"({"lidar_mode": "512x10"})", "data_format"},
      {R"({"data_format": {"columns_per_frame": 16, "columns_per_packet": 4,
           "pixels_per_column": 2, "udp_profile_lidar": "FIVE_WORD_PIXEL"}})",
       "FIVE_WORD_PIXEL"},
      {R"({"data_format": {"columns_per_frame": 16, "columns_per_packet": 4,
           "pixels_per_column": 2}, "beam_altitude_angles": [1], "beam_azimuth_angles": [1, 2]})",
       "beam_altitude_angles has 1 values, expected 2"},
      {R"({"data_format": {"columns_per_frame": 16, "columns_per_packet": 4,
           "pixels_per_column": 1}, "beam_altitude_angles": [1], "beam_azimuth_angles": [1],
           "lidar_origin_to_beam_origin_mm": 1})",
       "lidar_to_sensor_transform"},
  };
  for (const auto& c : cases) {
    absl::StatusOr<OusterSensorInfo> info = ParseOusterMetadata(c.json);
    EXPECT_TRUE(absl::IsInvalidArgument(info.status())) << c.json;
    EXPECT_THAT(info.status().message(), HasSubstr(c.says)) << info.status();
  }
}

}  // namespace
}  // namespace orchard::fusion
