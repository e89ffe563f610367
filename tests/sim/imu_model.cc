#include "imu_model.h"

#include "random.h"

namespace orchard::sim {

ImuModel::ImuModel(const SimKnobs& knobs, int session, uint64_t seed)
    : gyro_noise_(knobs.imu_gyro_noise_rps), accel_noise_(knobs.imu_accel_noise_mps2) {
  Rng rng(HashKey(seed, 0x1e0, static_cast<uint64_t>(session)));
  for (int i = 0; i < 3; ++i) gyro_bias_[i] = rng.Normal(0.0, knobs.imu_gyro_bias_rps);
  for (int i = 0; i < 3; ++i) accel_bias_[i] = rng.Normal(0.0, knobs.imu_accel_bias_mps2);
}

ImuSample ImuModel::Sample(const Trajectory& trajectory, double t, uint64_t noise_key) const {
  constexpr double kGravity = 9.80665;
  const Trajectory::Kinematics k = trajectory.KinematicsAt(t);
  const Eigen::Matrix3d body_from_world = k.world_from_body.linear().transpose();
  ImuSample sample;
  sample.angular_velocity = k.angular_velocity_body + gyro_bias_;
  sample.linear_acceleration =
      body_from_world * (k.acceleration_world + Eigen::Vector3d(0, 0, kGravity)) + accel_bias_;
  for (int i = 0; i < 3; ++i) {
    sample.angular_velocity[i] += gyro_noise_ * HashNormal(HashKey(noise_key, i));
    sample.linear_acceleration[i] += accel_noise_ * HashNormal(HashKey(noise_key, 3 + i));
  }
  return sample;
}

}  // namespace orchard::sim
