#pragma once

#include <cstdint>
#include <vector>

#include "geometry/pose.h"
#include "knobs.h"
#include "ouster_beams.h"
#include "ray_caster.h"
#include "trajectory.h"

namespace orchard::sim {

// One point in the ouster-ros PointCloud2 layout (point_step 48).
struct OusterPoint {
  float x, y, z, pad0;
  float intensity;
  uint32_t t;  // ns since the scan start
  uint16_t reflectivity;
  uint16_t ring;
  uint16_t ambient;
  uint16_t pad1;
  uint32_t range;  // mm
  uint8_t pad2[12];
};
static_assert(sizeof(OusterPoint) == 48, "ouster-ros point_step");

// An organised scan: rows = beams, columns = measurement columns (staggered, as ouster-ros
// publishes it); no return is all zeros.
struct LidarScan {
  double start_time_s = 0.0;  // session time of column 0
  int rows = 0;
  int columns = 0;
  std::vector<OusterPoint> points;  // index row * columns + column
};

// Ray casts every beam from the sensor pose at its column's time (the walk moves the
// sensor during the scan, so points carry motion distortion like the real sensor's).
// `scan` is overwritten (its buffer is reused from call to call).
void SimulateScan(const RayCaster& caster, const OusterBeams& beams, const Trajectory& trajectory,
                  const geometry::Pose& body_from_lidar, double start_time_s, const SimKnobs& knobs,
                  uint64_t noise_key, LidarScan& scan);

}  // namespace orchard::sim
