#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "knobs.h"
#include "trajectory.h"

namespace orchard::sim {

struct ImuSample {
  Eigen::Vector3d angular_velocity;     // rad/s, body frame
  Eigen::Vector3d linear_acceleration;  // specific force, m/s^2, body frame (+9.81 z at rest)
};

// An IMU rigidly on the body frame: true rates and specific force plus white noise and a
// constant per-session bias.
class ImuModel {
 public:
  ImuModel(const SimKnobs& knobs, int session, uint64_t seed);
  ImuSample Sample(const Trajectory& trajectory, double t, uint64_t noise_key) const;

 private:
  double gyro_noise_;
  double accel_noise_;
  Eigen::Vector3d gyro_bias_;
  Eigen::Vector3d accel_bias_;
};

}  // namespace orchard::sim
