#include "gps_model.h"

#include <cmath>

#include "random.h"

namespace orchard::sim {

geometry::Geodetic WorldToGeodetic(const SimKnobs& knobs, const Eigen::Vector3d& world) {
  const geometry::LocalTangentPlane plane(
      {knobs.gps_origin_lat_deg, knobs.gps_origin_lon_deg, knobs.gps_origin_alt_m});
  return plane.ToGeodetic(world);
}

GpsModel::GpsModel(const SimKnobs& knobs, int session, uint64_t seed) : knobs_(knobs) {
  Rng rng(HashKey(seed, 0x695, static_cast<uint64_t>(session)));
  const double s = knobs.gps_noise_m;
  bias_ = Eigen::Vector3d(rng.Normal(0, 0.7 * s), rng.Normal(0, 0.7 * s), rng.Normal(0, 0.5 * s));
  bias_wander_ = Eigen::Vector3d(rng.Normal(0, 0.5 * s), rng.Normal(0, 0.5 * s), 0.0);
}

GpsFix GpsModel::Fix(const Eigen::Vector3d& world_position, double t, uint64_t noise_key) const {
  const double s = knobs_.gps_noise_m;
  const Eigen::Vector3d white(HashNormal(HashKey(noise_key, 0)), HashNormal(HashKey(noise_key, 1)),
                              HashNormal(HashKey(noise_key, 2)));
  const Eigen::Vector3d p = world_position + bias_ + std::sin(t / 45.0) * bias_wander_ +
                            0.5 * s * white.cwiseProduct(Eigen::Vector3d(1, 1, 1));
  const geometry::Geodetic g = WorldToGeodetic(knobs_, p);
  GpsFix fix;
  fix.latitude_deg = g.lat_deg;
  fix.longitude_deg = g.lon_deg;
  fix.altitude_m = g.alt_m;
  fix.sigma_horizontal_m = s;
  fix.sigma_vertical_m = 1.5 * s;
  return fix;
}

}  // namespace orchard::sim
