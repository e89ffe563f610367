#include "lighting.h"

#include <cmath>

#include "random.h"

namespace orchard::sim {

Lighting SessionLighting(const SimKnobs& knobs, int session, uint64_t seed) {
  Rng rng(HashKey(seed, 0x119, 0x5e55, static_cast<uint64_t>(session)));
  Lighting light;
  const double elevation = rng.Uniform(35.0, 65.0) * M_PI / 180.0;
  const double azimuth = rng.Uniform(0.0, 2.0 * M_PI);
  light.sun_direction =
      Eigen::Vector3d(std::cos(elevation) * std::cos(azimuth),
                      std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  light.brightness = std::max(0.4, 1.0 + rng.Uniform(-1.0, 1.0) * knobs.light_brightness_var);
  const double warm = rng.Uniform(-1.0, 1.0) * knobs.light_white_balance_var;
  const double tint = rng.Uniform(-1.0, 1.0) * 0.5 * knobs.light_white_balance_var;
  light.white_balance = Eigen::Vector3d(1.0 + warm, 1.0 + tint, 1.0 - warm);
  light.shadow_strength = knobs.light_shadow_strength;
  return light;
}

}  // namespace orchard::sim
