#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "geometry/geodetic.h"
#include "knobs.h"

namespace orchard::sim {

struct GpsFix {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  double sigma_horizontal_m = 0.0;
  double sigma_vertical_m = 0.0;
};

// The geodetic position of a world point: world x is east, y north, z up (WGS84 tangent plane
// about gps_origin_*).
geometry::Geodetic WorldToGeodetic(const SimKnobs& knobs, const Eigen::Vector3d& world);

// A GNSS receiver at the body origin. World x is east, y north, z up, with the origin at
// gps_origin_*; errors are a slowly varying bias plus white noise.
class GpsModel {
 public:
  GpsModel(const SimKnobs& knobs, int session, uint64_t seed);
  GpsFix Fix(const Eigen::Vector3d& world_position, double t, uint64_t noise_key) const;

 private:
  const SimKnobs& knobs_;
  Eigen::Vector3d bias_;
  Eigen::Vector3d bias_wander_;
};

}  // namespace orchard::sim
