// Copyright 2024 Orchard4D authors.
//
// sensor_msgs/PointCloud2 -> fusion::LidarScan. Reads float32 x, y, z at any
// offsets and point_step (the ouster-ros layout, plain xyz and xyzi clouds)
// and, when present, the per-point time: `t` (uint32, ns since the scan
// start, ouster-ros) or `time` (float32, s since the header stamp). Field
// offsets are resolved once per cloud; the per-point loop only copies bytes.

#ifndef ORCHARD_SERVER_BAG_POINT_CLOUD_DECODER_H_
#define ORCHARD_SERVER_BAG_POINT_CLOUD_DECODER_H_

#include <sensor_msgs/PointCloud2.h>

#include "absl/status/statusor.h"
#include "fusion/sensor_data.h"

namespace orchard::bag {

// Drops returns with zero or non-finite x, y, z (no return). stamp_s is the
// header stamp; time_offset_s is empty when the cloud has no time field.
// Errors: InvalidArgument for layouts this does not read (big-endian, no
// float32 x/y/z, a time field of another type), DataLoss when `data` is
// shorter than the header says.
absl::StatusOr<fusion::LidarScan> DecodePointCloud(const sensor_msgs::PointCloud2& cloud);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_POINT_CLOUD_DECODER_H_
