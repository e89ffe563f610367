#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "knobs.h"

namespace orchard::sim {

// Per-session light: the sun's direction (unit, towards the sun), brightness, white balance.
struct Lighting {
  Eigen::Vector3d sun_direction = Eigen::Vector3d(0.3, 0.3, 0.9).normalized();
  double brightness = 1.0;
  Eigen::Vector3d white_balance = Eigen::Vector3d::Ones();  // per-channel gains
  double shadow_strength = 0.6;
};

Lighting SessionLighting(const SimKnobs& knobs, int session, uint64_t seed);

}  // namespace orchard::sim
