#include "fusion/ouster_packets.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

constexpr int kPacketHeaderBytes = 32;
constexpr int kPacketFooterBytes = 32;

uint64_t Read(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

const nlohmann::json* Field(const nlohmann::json& root, const char* group, const char* key) {
  if (root.contains(key)) return &root[key];
  if (group != nullptr && root.contains(group) && root[group].is_object() &&
      root[group].contains(key)) {
    return &root[group][key];
  }
  return nullptr;
}

absl::StatusOr<std::vector<double>> Numbers(const nlohmann::json& root, const char* group,
                                            const char* key, size_t expected) {
  const nlohmann::json* f = Field(root, group, key);
  if (f == nullptr || !f->is_array()) {
    return absl::InvalidArgumentError(absl::StrCat("Ouster metadata: no ", key, " array"));
  }
  std::vector<double> out;
  for (const nlohmann::json& v : *f) {
    if (!v.is_number()) {
      return absl::InvalidArgumentError(
          absl::StrCat("Ouster metadata: ", key, " holds a ", v.type_name(), ", not a number"));
    }
    out.push_back(v.get<double>());
  }
  if (expected > 0 && out.size() != expected) {
    return absl::InvalidArgumentError(absl::StrCat("Ouster metadata: ", key, " has ", out.size(),
                                                   " values, expected ", expected));
  }
  return out;
}

absl::StatusOr<int> Integer(const nlohmann::json& root, const char* group, const char* key) {
  const nlohmann::json* f = Field(root, group, key);
  if (f == nullptr || !f->is_number_integer()) {
    return absl::InvalidArgumentError(absl::StrCat("Ouster metadata: no integer ", key));
  }
  return f->get<int>();
}

absl::StatusOr<OusterProfile> ProfileOf(const std::string& name) {
  if (name == "LEGACY") return OusterProfile::kLegacy;
  if (name == "RNG19_RFL8_SIG16_NIR16") return OusterProfile::kSingleReturn;
  if (name == "RNG15_RFL8_NIR8") return OusterProfile::kLowData;
  return absl::InvalidArgumentError(
      absl::StrCat("Ouster metadata: udp_profile_lidar ", name,
                   " is not read (LEGACY, RNG19_RFL8_SIG16_NIR16 and RNG15_RFL8_NIR8 are)"));
}

// Frames per second of a "1024x10" mode; 10 when it does not say.
double FrameRate(const std::string& mode) {
  const size_t x = mode.find('x');
  if (x == std::string::npos) return 10.0;
  const double rate = std::atof(mode.c_str() + x + 1);
  return rate > 0.0 ? rate : 10.0;
}

}  // namespace

int OusterSensorInfo::BytesPerPixel() const { return profile == OusterProfile::kLowData ? 4 : 12; }

int OusterSensorInfo::ColumnBytes() const {
  const bool legacy = profile == OusterProfile::kLegacy;
  return (legacy ? 16 : 12) + pixels_per_column * BytesPerPixel() + (legacy ? 4 : 0);
}

int OusterSensorInfo::PacketBytes() const {
  const int frame = profile == OusterProfile::kLegacy ? 0 : kPacketHeaderBytes + kPacketFooterBytes;
  return frame + columns_per_packet * ColumnBytes();
}

absl::Status OusterSensorInfo::Validate() const {
  if (columns_per_frame <= 0 || columns_per_frame > 4096) {
    return absl::InvalidArgumentError("Ouster metadata: columns_per_frame must be in [1, 4096]");
  }
  if (columns_per_packet <= 0 || columns_per_packet > columns_per_frame) {
    return absl::InvalidArgumentError(
        "Ouster metadata: columns_per_packet must be in [1, columns_per_frame]");
  }
  if (pixels_per_column <= 0 || pixels_per_column > 256) {
    return absl::InvalidArgumentError("Ouster metadata: pixels_per_column must be in [1, 256]");
  }
  if (beam_altitude_deg.size() != static_cast<size_t>(pixels_per_column) ||
      beam_azimuth_deg.size() != static_cast<size_t>(pixels_per_column)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "Ouster metadata: ", beam_altitude_deg.size(), " altitude and ", beam_azimuth_deg.size(),
        " azimuth angles for ", pixels_per_column, " pixels per column"));
  }
  for (size_t i = 0; i < beam_altitude_deg.size(); ++i) {
    if (!(std::abs(beam_altitude_deg[i]) <= 90.0) || !(std::abs(beam_azimuth_deg[i]) <= 180.0)) {
      return absl::InvalidArgumentError(
          absl::StrCat("Ouster metadata: beam ", i, " has an angle out of range"));
    }
  }
  if (!lidar_to_sensor_mm.allFinite() || !std::isfinite(beam_origin_mm)) {
    return absl::InvalidArgumentError("Ouster metadata: a transform is not finite");
  }
  return absl::OkStatus();
}

absl::StatusOr<OusterSensorInfo> ParseOusterMetadata(std::string_view json) {
  const nlohmann::json root = nlohmann::json::parse(json, nullptr, /*allow_exceptions=*/false);
  if (root.is_discarded() || !root.is_object()) {
    return absl::InvalidArgumentError("Ouster metadata is not a JSON object");
  }
  OusterSensorInfo info;
  const nlohmann::json* format = Field(root, nullptr, "data_format");
  if (format == nullptr) format = Field(root, nullptr, "lidar_data_format");
  if (format == nullptr || !format->is_object()) {
    return absl::InvalidArgumentError("Ouster metadata: no data_format (or lidar_data_format)");
  }
  absl::StatusOr<int> columns = Integer(*format, nullptr, "columns_per_frame");
  absl::StatusOr<int> per_packet = Integer(*format, nullptr, "columns_per_packet");
  absl::StatusOr<int> pixels = Integer(*format, nullptr, "pixels_per_column");
  for (const absl::StatusOr<int>* v : {&columns, &per_packet, &pixels}) {
    if (!v->ok()) return v->status();
  }
  info.columns_per_frame = *columns;
  info.columns_per_packet = *per_packet;
  info.pixels_per_column = *pixels;

  std::string profile = "LEGACY";
  if (const nlohmann::json* p = Field(*format, nullptr, "udp_profile_lidar")) {
    if (!p->is_string())
      return absl::InvalidArgumentError("Ouster metadata: bad udp_profile_lidar");
    profile = p->get<std::string>();
  } else if (const nlohmann::json* c = Field(root, "config_params", "udp_profile_lidar")) {
    if (c->is_string()) profile = c->get<std::string>();
  }
  absl::StatusOr<OusterProfile> parsed = ProfileOf(profile);
  if (!parsed.ok()) return parsed.status();
  info.profile = *parsed;
  if (const nlohmann::json* mode = Field(root, "config_params", "lidar_mode");
      mode != nullptr && mode->is_string()) {
    info.lidar_mode = mode->get<std::string>();
  }

  const size_t n = static_cast<size_t>(std::max(0, info.pixels_per_column));
  absl::StatusOr<std::vector<double>> altitude =
      Numbers(root, "beam_intrinsics", "beam_altitude_angles", n);
  if (!altitude.ok()) return altitude.status();
  absl::StatusOr<std::vector<double>> azimuth =
      Numbers(root, "beam_intrinsics", "beam_azimuth_angles", n);
  if (!azimuth.ok()) return azimuth.status();
  info.beam_altitude_deg = *std::move(altitude);
  info.beam_azimuth_deg = *std::move(azimuth);

  const nlohmann::json* origin = Field(root, "beam_intrinsics", "lidar_origin_to_beam_origin_mm");
  if (origin == nullptr || !origin->is_number()) {
    return absl::InvalidArgumentError("Ouster metadata: no lidar_origin_to_beam_origin_mm");
  }
  info.beam_origin_mm = origin->get<double>();
  info.beam_offset_x_mm = info.beam_origin_mm;
  if (Field(root, "beam_intrinsics", "beam_to_lidar_transform") != nullptr) {
    absl::StatusOr<std::vector<double>> b =
        Numbers(root, "beam_intrinsics", "beam_to_lidar_transform", 16);
    if (!b.ok()) return b.status();
    info.beam_offset_x_mm = (*b)[3];
    info.beam_offset_z_mm = (*b)[11];
  }
  absl::StatusOr<std::vector<double>> to_sensor =
      Numbers(root, "lidar_intrinsics", "lidar_to_sensor_transform", 16);
  if (!to_sensor.ok()) return to_sensor.status();
  for (int r = 0; r < 4; ++r) {
    for (int c = 0; c < 4; ++c) info.lidar_to_sensor_mm(r, c) = (*to_sensor)[4 * r + c];
  }
  if (Field(root, "imu_intrinsics", "imu_to_sensor_transform") != nullptr) {
    absl::StatusOr<std::vector<double>> imu =
        Numbers(root, "imu_intrinsics", "imu_to_sensor_transform", 16);
    if (!imu.ok()) return imu.status();
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) info.imu_to_sensor_mm(r, c) = (*imu)[4 * r + c];
    }
  }
  if (const nlohmann::json* p = Field(*format, nullptr, "udp_profile_imu");
      p != nullptr && p->is_string()) {
    info.imu_profile = p->get<std::string>();
  } else if (const nlohmann::json* c = Field(root, "config_params", "udp_profile_imu");
             c != nullptr && c->is_string()) {
    info.imu_profile = c->get<std::string>();
  }
  if (absl::Status valid = info.Validate(); !valid.ok()) return valid;
  return info;
}

absl::StatusOr<OusterImuPacket> DecodeOusterImuPacket(const uint8_t* data, size_t size) {
  if (size != kOusterImuPacketBytes) {
    return absl::DataLossError(absl::StrCat("Ouster IMU packet of ", size, " bytes, expected ",
                                            kOusterImuPacketBytes, " (LEGACY IMU profile)"));
  }
  auto float_at = [data](int offset) {
    const uint32_t bits = static_cast<uint32_t>(Read(data + offset, 4));
    float v = 0.0f;
    std::memcpy(&v, &bits, sizeof v);
    return static_cast<double>(v);
  };
  constexpr double kStandardGravity = 9.80665;
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  OusterImuPacket p;
  p.system_ns = Read(data, 8);
  p.accel_ns = Read(data + 8, 8);
  p.gyro_ns = Read(data + 16, 8);
  p.acceleration_mps2 =
      kStandardGravity * Eigen::Vector3d(float_at(24), float_at(28), float_at(32));
  p.angular_velocity_rps = kRadPerDeg * Eigen::Vector3d(float_at(36), float_at(40), float_at(44));
  if (!p.acceleration_mps2.allFinite() || !p.angular_velocity_rps.allFinite()) {
    return absl::DataLossError("Ouster IMU packet with a reading that is not a number");
  }
  return p;
}

namespace {

uint32_t RangeOf(OusterProfile profile, const uint8_t* pixel) {
  switch (profile) {
    case OusterProfile::kLegacy:
      return static_cast<uint32_t>(Read(pixel, 4) & 0xfffffu);
    case OusterProfile::kSingleReturn:
      return static_cast<uint32_t>(Read(pixel, 4) & 0x7ffffu);
    case OusterProfile::kLowData:
      return static_cast<uint32_t>(Read(pixel, 2) & 0x7fffu) << 3;
  }
  return 0;
}

// Checks the packet's size and measurement ids; fills its frame id and column headers.
absl::Status ReadHeaders(const OusterSensorInfo& info, const uint8_t* data, size_t size,
                         int* frame_id, std::vector<OusterColumnHeader>* columns) {
  if (static_cast<int64_t>(size) != info.PacketBytes()) {
    return absl::DataLossError(absl::StrCat("an Ouster lidar packet of ", size, " bytes, expected ",
                                            info.PacketBytes(), " for this sensor's metadata"));
  }
  const bool legacy = info.profile == OusterProfile::kLegacy;
  const uint8_t* column = data + (legacy ? 0 : kPacketHeaderBytes);
  *frame_id = legacy ? static_cast<int>(Read(column + 10, 2)) : static_cast<int>(Read(data + 2, 2));
  columns->resize(info.columns_per_packet);
  for (OusterColumnHeader& out : *columns) {
    out.timestamp_ns = Read(column, 8);
    out.measurement_id = static_cast<int>(Read(column + 8, 2));
    out.valid = legacy ? Read(column + info.ColumnBytes() - 4, 4) == 0xffffffffu
                       : (Read(column + 10, 2) & 1u) != 0;
    out.pixels = column + (legacy ? 16 : 12);
    if (out.measurement_id >= info.columns_per_frame) {
      return absl::InvalidArgumentError(absl::StrCat("an Ouster lidar packet with measurement id ",
                                                     out.measurement_id, " in a frame of ",
                                                     info.columns_per_frame, " columns"));
    }
    column += info.ColumnBytes();
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<OusterPacket> DecodeOusterPacket(const OusterSensorInfo& info, const uint8_t* data,
                                                size_t size) {
  OusterPacket packet;
  std::vector<OusterColumnHeader> headers;
  if (absl::Status read = ReadHeaders(info, data, size, &packet.frame_id, &headers); !read.ok()) {
    return read;
  }
  const int pixel_bytes = info.BytesPerPixel();
  for (const OusterColumnHeader& h : headers) {
    OusterColumn out;
    out.timestamp_ns = h.timestamp_ns;
    out.measurement_id = h.measurement_id;
    out.valid = h.valid;
    out.range_mm.assign(info.pixels_per_column, 0);
    for (int p = 0; p < info.pixels_per_column && h.valid; ++p) {
      out.range_mm[p] = RangeOf(info.profile, h.pixels + p * pixel_bytes);
    }
    packet.columns.push_back(std::move(out));
  }
  return packet;
}

OusterScanBuilder::OusterScanBuilder(OusterSensorInfo info)
    : info_(std::move(info)),
      ranges_mm_(static_cast<size_t>(info_.columns_per_frame) * info_.pixels_per_column, 0),
      timestamps_ns_(info_.columns_per_frame, 0),
      seen_(info_.columns_per_frame, 0) {
  const int w = info_.columns_per_frame, h = info_.pixels_per_column;
  const Eigen::Matrix3d rotation = info_.lidar_to_sensor_mm.topLeftCorner<3, 3>();
  const Eigen::Vector3d translation = info_.lidar_to_sensor_mm.topRightCorner<3, 1>();
  direction_m_.resize(static_cast<size_t>(w) * h);
  offset_m_.resize(direction_m_.size());
  for (int m = 0; m < w; ++m) {
    const double encoder = 2.0 * M_PI * (1.0 - static_cast<double>(m) / w);
    for (int p = 0; p < h; ++p) {
      const double azimuth = -info_.beam_azimuth_deg[p] * M_PI / 180.0;
      const double altitude = info_.beam_altitude_deg[p] * M_PI / 180.0;
      const Eigen::Vector3d d(std::cos(encoder + azimuth) * std::cos(altitude),
                              std::sin(encoder + azimuth) * std::cos(altitude), std::sin(altitude));
      const Eigen::Vector3d o(
          info_.beam_offset_x_mm * std::cos(encoder) - info_.beam_origin_mm * d.x(),
          info_.beam_offset_x_mm * std::sin(encoder) - info_.beam_origin_mm * d.y(),
          info_.beam_offset_z_mm - info_.beam_origin_mm * d.z());
      const size_t i = static_cast<size_t>(m) * h + p;
      // A range in mm times the direction is a point in mm: both scaled to metres.
      direction_m_[i] = (rotation * d).cast<float>();
      offset_m_[i] = (1e-3 * (rotation * o + translation)).cast<float>();
    }
  }
}

absl::StatusOr<std::optional<LidarScan>> OusterScanBuilder::Add(const uint8_t* data, size_t size,
                                                                double stamp_s) {
  int frame_id = 0;
  if (absl::Status read = ReadHeaders(info_, data, size, &frame_id, &headers_); !read.ok()) {
    return read;
  }
  std::optional<LidarScan> done;
  if (frame_id_ && *frame_id_ != frame_id) done = Flush();
  if (!frame_id_) {
    frame_id_ = frame_id;
    const uint64_t first = headers_.front().timestamp_ns, last = headers_.back().timestamp_ns;
    const double span_s = last >= first ? 1e-9 * static_cast<double>(last - first) : 0.0;
    frame_stamp_s_ = stamp_s - (span_s < 0.05 ? span_s : 0.0);
  }
  const int h = info_.pixels_per_column, pixel_bytes = info_.BytesPerPixel();
  for (const OusterColumnHeader& c : headers_) {
    const int m = c.measurement_id;
    if (seen_[m]) ++duplicate_columns_;
    seen_[m] = 1;
    timestamps_ns_[m] = c.timestamp_ns;
    uint32_t* out = ranges_mm_.data() + static_cast<size_t>(m) * h;
    for (int p = 0; p < h; ++p) {
      out[p] = c.valid ? RangeOf(info_.profile, c.pixels + p * pixel_bytes) : 0;
    }
  }
  return done;
}

std::optional<LidarScan> OusterScanBuilder::Flush() {
  if (!frame_id_) return std::nullopt;
  LidarScan scan = Build();
  frame_id_.reset();
  std::fill(seen_.begin(), seen_.end(), 0);
  return scan;
}

LidarScan OusterScanBuilder::Build() {
  LidarScan scan;
  scan.stamp_s = frame_stamp_s_;
  const int w = info_.columns_per_frame, h = info_.pixels_per_column;
  // Column times from the sensor clock when they run forward within one rotation's time, else
  // from the column's place in the rotation.
  std::optional<uint64_t> first_ns;
  int first_m = 0;
  bool clock_usable = true;
  uint64_t previous = 0;
  size_t returns = 0;
  for (int m = 0; m < w; ++m) {
    if (!seen_[m]) continue;
    const uint64_t t = timestamps_ns_[m];
    if (!first_ns) {
      first_ns = t;
      first_m = m;
    } else if (t < previous) {
      clock_usable = false;
    }
    previous = t;
    const uint32_t* r = ranges_mm_.data() + static_cast<size_t>(m) * h;
    for (int p = 0; p < h; ++p) returns += r[p] != 0;
  }
  const double period_s = 1.0 / FrameRate(info_.lidar_mode);
  if (first_ns && 1e-9 * static_cast<double>(previous - *first_ns) > 2.0 * period_s) {
    clock_usable = false;
  }
  scan.points.reserve(returns);
  scan.time_offset_s.reserve(returns);
  for (int m = 0; m < w; ++m) {
    if (!seen_[m]) continue;
    const float t =
        static_cast<float>(clock_usable ? 1e-9 * static_cast<double>(timestamps_ns_[m] - *first_ns)
                                        : period_s * (m - first_m) / w);
    const size_t row0 = static_cast<size_t>(m) * h;
    for (int p = 0; p < h; ++p) {
      const uint32_t r = ranges_mm_[row0 + p];
      if (r == 0) continue;
      scan.points.push_back(static_cast<float>(r) * 1e-3f * direction_m_[row0 + p] +
                            offset_m_[row0 + p]);
      scan.time_offset_s.push_back(t);
    }
  }
  return scan;
}

}  // namespace orchard::fusion
