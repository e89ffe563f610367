// Copyright 2024 Orchard4D authors.

#include "server/bag/point_cloud_decoder.h"

#include <sensor_msgs/PointField.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"

namespace orchard::bag {
namespace {

using sensor_msgs::PointField;

int FieldSize(uint8_t datatype) {
  switch (datatype) {
    case PointField::INT8:
    case PointField::UINT8:
      return 1;
    case PointField::INT16:
    case PointField::UINT16:
      return 2;
    case PointField::INT32:
    case PointField::UINT32:
    case PointField::FLOAT32:
      return 4;
    case PointField::FLOAT64:
      return 8;
    default:
      return 0;
  }
}

const char* TypeName(uint8_t datatype) {
  switch (datatype) {
    case PointField::INT8:
      return "INT8";
    case PointField::UINT8:
      return "UINT8";
    case PointField::INT16:
      return "INT16";
    case PointField::UINT16:
      return "UINT16";
    case PointField::INT32:
      return "INT32";
    case PointField::UINT32:
      return "UINT32";
    case PointField::FLOAT32:
      return "FLOAT32";
    case PointField::FLOAT64:
      return "FLOAT64";
    default:
      return "unknown";
  }
}

const PointField* FindField(const sensor_msgs::PointCloud2& cloud, const char* name) {
  for (const PointField& field : cloud.fields) {
    if (field.name == name) return &field;
  }
  return nullptr;
}

absl::Status CheckField(const sensor_msgs::PointCloud2& cloud, const PointField& field,
                        uint8_t expected) {
  if (field.datatype != expected) {
    return absl::InvalidArgumentError(absl::StrCat("point field '", field.name, "' is ",
                                                   TypeName(field.datatype), ", expected ",
                                                   TypeName(expected)));
  }
  const uint64_t end = uint64_t{field.offset} + FieldSize(field.datatype);
  if (end > cloud.point_step) {
    return absl::InvalidArgumentError(absl::StrCat("point field '", field.name, "' at offset ",
                                                   field.offset, " does not fit point_step ",
                                                   cloud.point_step));
  }
  return absl::OkStatus();
}

enum class TimeField { kNone, kNanosU32, kSecondsF32 };

}  // namespace

absl::StatusOr<fusion::LidarScan> DecodePointCloud(const sensor_msgs::PointCloud2& cloud) {
  if (cloud.is_bigendian) {
    return absl::InvalidArgumentError("big-endian point clouds are not supported");
  }
  const PointField* fx = FindField(cloud, "x");
  const PointField* fy = FindField(cloud, "y");
  const PointField* fz = FindField(cloud, "z");
  if (fx == nullptr || fy == nullptr || fz == nullptr) {
    return absl::InvalidArgumentError("point cloud has no x, y, z fields");
  }
  for (const PointField* field : {fx, fy, fz}) {
    if (absl::Status ok = CheckField(cloud, *field, PointField::FLOAT32); !ok.ok()) return ok;
  }
  TimeField time_kind = TimeField::kNone;
  uint32_t time_offset = 0;
  if (const PointField* t = FindField(cloud, "t")) {
    if (absl::Status ok = CheckField(cloud, *t, PointField::UINT32); !ok.ok()) return ok;
    time_kind = TimeField::kNanosU32;
    time_offset = t->offset;
  } else if (const PointField* time = FindField(cloud, "time")) {
    if (absl::Status ok = CheckField(cloud, *time, PointField::FLOAT32); !ok.ok()) return ok;
    time_kind = TimeField::kSecondsF32;
    time_offset = time->offset;
  }

  const uint64_t width = cloud.width;
  const uint64_t height = cloud.height;
  const uint64_t step = cloud.point_step;
  if (width * height > 0 && cloud.row_step < width * step) {
    return absl::InvalidArgumentError(
        absl::StrCat("row_step ", cloud.row_step, " < width ", width, " * point_step ", step));
  }
  const uint64_t needed = height == 0 ? 0 : (height - 1) * cloud.row_step + width * step;
  if (cloud.data.size() < needed) {
    return absl::DataLossError(absl::StrCat("point cloud data has ", cloud.data.size(), " bytes, ",
                                            height, " x ", width, " points need ", needed));
  }

  fusion::LidarScan scan;
  scan.stamp_s = cloud.header.stamp.toSec();
  const uint64_t count = width * height;
  scan.points.resize(count);
  if (time_kind != TimeField::kNone) scan.time_offset_s.resize(count);
  const bool packed_xyz = fy->offset == fx->offset + 4 && fz->offset == fx->offset + 8;
  const uint32_t ox = fx->offset;
  const uint32_t oy = fy->offset;
  const uint32_t oz = fz->offset;

  size_t kept = 0;
  Eigen::Vector3f* out = scan.points.data();
  float* out_time = scan.time_offset_s.data();
  for (uint64_t row = 0; row < height; ++row) {
    const uint8_t* point = cloud.data.data() + row * cloud.row_step;
    for (uint64_t column = 0; column < width; ++column, point += step) {
      float xyz[3];
      if (packed_xyz) {
        std::memcpy(xyz, point + ox, sizeof(xyz));
      } else {
        std::memcpy(&xyz[0], point + ox, 4);
        std::memcpy(&xyz[1], point + oy, 4);
        std::memcpy(&xyz[2], point + oz, 4);
      }
      // Non-finite sums are non-finite; zero returns are exactly zero.
      if (!std::isfinite(xyz[0] + xyz[1] + xyz[2])) continue;
      if (xyz[0] == 0.0f && xyz[1] == 0.0f && xyz[2] == 0.0f) continue;
      out[kept] = Eigen::Vector3f(xyz[0], xyz[1], xyz[2]);
      if (time_kind == TimeField::kNanosU32) {
        uint32_t ns;
        std::memcpy(&ns, point + time_offset, 4);
        out_time[kept] = static_cast<float>(ns) * 1e-9f;
      } else if (time_kind == TimeField::kSecondsF32) {
        std::memcpy(&out_time[kept], point + time_offset, 4);
      }
      ++kept;
    }
  }
  scan.points.resize(kept);
  if (time_kind != TimeField::kNone) scan.time_offset_s.resize(kept);
  return scan;
}

}  // namespace orchard::bag
