// Copyright 2024 Orchard4D authors.
//
// Streaming speed of the bag frame source: streams the bags given on the
// command line (one session) into a sink that does nothing and prints MB/s,
// scans/s and images/s.
//
//   frame_source_bench [--require-masks] [--readers N] BAG [BAG...]
//   frame_source_bench --decode-scan COLUMNS   # PointCloud2 decode alone, 128 x COLUMNS
//   frame_source_bench --decode-packets COLUMNS  # the same scan as raw Ouster packets

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "fusion/ouster_packets.h"
#include "server/bag/frame_source.h"
#include "server/bag/point_cloud_decoder.h"
#include "tests/sim/ouster_packet_encoder.h"

namespace {

class NoOpSink : public orchard::bag::SensorSink {
 public:
  absl::Status OnCameraModel(const orchard::geometry::CameraModel&, double) override {
    return absl::OkStatus();
  }
  absl::Status OnStaticTransform(const std::string&, const std::string&,
                                 const orchard::geometry::Pose&) override {
    return absl::OkStatus();
  }
  absl::Status OnPose(const orchard::fusion::PoseSample&) override { return absl::OkStatus(); }
  absl::Status OnScan(orchard::fusion::LidarScan) override { return absl::OkStatus(); }
  absl::Status OnFrame(orchard::fusion::CameraFrame) override { return absl::OkStatus(); }
};

// Decodes a synthetic ouster-ros cloud (128 beams, 48-byte points, 10 % no
// returns) repeatedly and prints the time per scan.
int DecodeScanBench(int columns) {
  sensor_msgs::PointCloud2 cloud;
  cloud.height = 128;
  cloud.width = static_cast<uint32_t>(columns);
  const std::pair<const char*, uint32_t> fields[] = {
      {"x", 0}, {"y", 4}, {"z", 8}, {"intensity", 16}, {"t", 20}};
  for (const auto& [name, offset] : fields) {
    sensor_msgs::PointField field;
    field.name = name;
    field.offset = offset;
    field.datatype = std::string(name) == "t" ? sensor_msgs::PointField::UINT32
                                              : sensor_msgs::PointField::FLOAT32;
    field.count = 1;
    cloud.fields.push_back(field);
  }
  cloud.point_step = 48;
  cloud.row_step = 48 * cloud.width;
  cloud.data.assign(static_cast<size_t>(cloud.row_step) * cloud.height, 0);
  for (size_t i = 0; i < static_cast<size_t>(cloud.width) * cloud.height; ++i) {
    if (i % 10 == 3) continue;  // no return
    const float xyz[3] = {1.0f + 0.001f * i, 2.0f, 0.5f};
    const uint32_t t = static_cast<uint32_t>((i % cloud.width) * 48828);
    std::memcpy(cloud.data.data() + i * 48, xyz, sizeof(xyz));
    std::memcpy(cloud.data.data() + i * 48 + 20, &t, sizeof(t));
  }
  constexpr int kRepeats = 200;
  size_t points = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kRepeats; ++i) {
    absl::StatusOr<orchard::fusion::LidarScan> scan = orchard::bag::DecodePointCloud(cloud);
    if (!scan.ok()) {
      std::fprintf(stderr, "error: %s\n", std::string(scan.status().message()).c_str());
      return 1;
    }
    points += scan->points.size();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("PointCloud2 128 x %d (%.1f MB): %.3f ms per scan, %.0f scans/s, %.1f Mpoints/s\n",
              columns, 1e-6 * static_cast<double>(cloud.data.size()), 1e3 * seconds / kRepeats,
              kRepeats / seconds, 1e-6 * static_cast<double>(points) / seconds);
  return 0;
}

// One rotation of a 128-beam sensor in RNG19_RFL8_SIG16_NIR16 packets of 16 columns (10 % no
// returns), through OusterScanBuilder repeatedly; prints the time per scan.
int DecodePacketsBench(int columns) {
  orchard::fusion::OusterSensorInfo info;
  info.lidar_mode = std::to_string(columns) + "x10";
  info.profile = orchard::fusion::OusterProfile::kSingleReturn;
  info.columns_per_frame = columns;
  info.pixels_per_column = 128;
  for (int i = 0; i < 128; ++i) {
    info.beam_altitude_deg.push_back(45.0 - 90.0 * i / 127);
    info.beam_azimuth_deg.push_back(i % 4 == 0 ? 10.0 : -3.0);
  }
  info.beam_origin_mm = info.beam_offset_x_mm = 27.67;
  if (absl::Status valid = info.Validate(); !valid.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(valid.message()).c_str());
    return 1;
  }
  std::vector<std::vector<uint8_t>> packets[2];
  for (int frame = 0; frame < 2; ++frame) {
    for (int first = 0; first < columns; first += info.columns_per_packet) {
      packets[frame].push_back(orchard::fusion::testing::EncodePacket(
          info, frame, first,
          [&](int c, int r) { return (c * 128 + r) % 10 == 3 ? 0u : 1000u + 7u * r; }, 0, 48828));
    }
  }
  orchard::fusion::OusterScanBuilder builder(info);
  constexpr int kRepeats = 200;
  size_t points = 0, bytes = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < kRepeats; ++i) {
    for (const std::vector<uint8_t>& p : packets[i % 2]) {
      absl::StatusOr<std::optional<orchard::fusion::LidarScan>> done =
          builder.Add(p.data(), p.size(), 0.1 * i);
      if (!done.ok()) {
        std::fprintf(stderr, "error: %s\n", std::string(done.status().message()).c_str());
        return 1;
      }
      if (*done) points += (*done)->points.size();
      bytes += p.size();
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("Ouster packets 128 x %d (%.1f MB): %.3f ms per scan, %.0f scans/s, %.1f Mpoints/s\n",
              columns, 1e-6 * static_cast<double>(bytes) / kRepeats, 1e3 * seconds / kRepeats,
              kRepeats / seconds, 1e-6 * static_cast<double>(points) / seconds);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  orchard::bag::StreamOptions options;
  std::vector<std::string> bags;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--decode-scan") == 0 && i + 1 < argc) {
      return DecodeScanBench(std::atoi(argv[i + 1]));
    }
    if (std::strcmp(argv[i], "--decode-packets") == 0 && i + 1 < argc) {
      return DecodePacketsBench(std::atoi(argv[i + 1]));
    }
    if (std::strcmp(argv[i], "--require-masks") == 0) {
      options.require_masks = true;
    } else if (std::strcmp(argv[i], "--readers") == 0 && i + 1 < argc) {
      options.bag_readers = std::atoi(argv[++i]);
    } else {
      bags.emplace_back(argv[i]);
    }
  }
  if (bags.empty()) {
    std::fprintf(stderr,
                 "usage: %s [--require-masks] [--readers N] BAG [BAG...] | --decode-scan COLUMNS\n",
                 argv[0]);
    return 2;
  }
  uint64_t file_bytes = 0;
  for (const std::string& bag : bags) {
    std::error_code error;
    file_bytes += std::filesystem::file_size(bag, error);
  }
  NoOpSink sink;
  orchard::bag::StreamStats stats;
  const auto start = std::chrono::steady_clock::now();
  const absl::Status status =
      orchard::bag::StreamSession(bags, orchard::bag::SensorProfile(), options, sink, &stats);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!status.ok()) {
    std::fprintf(stderr, "error: %s\n", std::string(status.message()).c_str());
    return 1;
  }
  const double mb = 1e-6 * static_cast<double>(file_bytes);
  const double message_mb = 1e-6 * static_cast<double>(stats.message_bytes);
  std::printf("bags %d, %.1f MB on disk, %.1f MB of messages, %.3f s\n", stats.bags, mb, message_mb,
              seconds);
  std::printf("%.1f MB/s (file), %.1f MB/s (messages)\n", mb / seconds, message_mb / seconds);
  std::printf("%d bag readers: %llu chunk loads\n", options.bag_readers,
              static_cast<unsigned long long>(stats.chunk_loads));
  std::printf("%llu scans: %.1f scans/s, %.2f Mpoints/s\n",
              static_cast<unsigned long long>(stats.scans), stats.scans / seconds,
              1e-6 * static_cast<double>(stats.points) / seconds);
  std::printf("%llu images (%llu with masks): %.1f images/s\n",
              static_cast<unsigned long long>(stats.frames),
              static_cast<unsigned long long>(stats.frames_with_labels), stats.frames / seconds);
  std::printf("%llu poses, %llu IMU, %llu GPS, %llu skipped, %zu warnings\n",
              static_cast<unsigned long long>(stats.poses),
              static_cast<unsigned long long>(stats.imu_samples),
              static_cast<unsigned long long>(stats.gps_fixes),
              static_cast<unsigned long long>(stats.SkippedTotal()), stats.warnings.size());
  for (const std::string& warning : stats.warnings) std::printf("  warning: %s\n", warning.c_str());
  for (const auto& [reason, count] : stats.skipped) {
    std::printf("  skipped %s: %llu\n", reason.c_str(), static_cast<unsigned long long>(count));
  }
  return 0;
}
