#pragma once

#include <cstdint>

#include "geometry/pose.h"
#include "knobs.h"

namespace orchard::sim {

// Odometry as a LiDAR-inertial odometry would report it: the true pose in the session's
// odometry frame plus a drift whose position error grows at odom_drift_percent of the
// distance travelled (in a slowly turning direction) and whose heading error grows at
// odom_yaw_drift_deg_per_100m.
class OdometryDrift {
 public:
  OdometryDrift(const SimKnobs& knobs, int session, uint64_t seed);

  // Call with the true odom_from_body poses in time order.
  geometry::Pose Apply(const geometry::Pose& odom_from_body);
  double distance_m() const { return distance_m_; }

 private:
  double fraction_;
  double yaw_per_m_;
  double heading0_;
  double wander_phase_;
  double distance_m_ = 0.0;
  bool has_last_ = false;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
};

}  // namespace orchard::sim
