#include "odometry_drift.h"

#include <cmath>

#include "random.h"

namespace orchard::sim {

OdometryDrift::OdometryDrift(const SimKnobs& knobs, int session, uint64_t seed) {
  Rng rng(HashKey(seed, 0x0d0, static_cast<uint64_t>(session)));
  fraction_ = knobs.odom_drift_percent / 100.0;
  yaw_per_m_ =
      (rng.Bernoulli(0.5) ? 1.0 : -1.0) * knobs.odom_yaw_drift_deg_per_100m / 100.0 * M_PI / 180.0;
  heading0_ = rng.Uniform(0.0, 2.0 * M_PI);
  wander_phase_ = rng.Uniform(0.0, 2.0 * M_PI);
}

geometry::Pose OdometryDrift::Apply(const geometry::Pose& odom_from_body) {
  if (has_last_) distance_m_ += (odom_from_body.translation() - last_).norm();
  last_ = odom_from_body.translation();
  has_last_ = true;
  const double heading = heading0_ + 0.6 * std::sin(distance_m_ / 15.0 + wander_phase_);
  const Eigen::Vector3d direction =
      Eigen::Vector3d(std::cos(heading), std::sin(heading),
                      0.15 * std::sin(distance_m_ / 7.0 + wander_phase_))
          .normalized();
  geometry::Pose drifted = odom_from_body;
  drifted.translation() += fraction_ * distance_m_ * direction;
  drifted.linear() =
      Eigen::AngleAxisd(yaw_per_m_ * distance_m_, Eigen::Vector3d::UnitZ()).toRotationMatrix() *
      odom_from_body.linear();
  return drifted;
}

}  // namespace orchard::sim
