#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "geometry/pose.h"
#include "knobs.h"

namespace orchard::sim {

// The walk of one session: along each side of each row, around the row ends, the body x axis
// (camera optical axis) facing the trees, with speed changes and body sway. World frame:
// x along the rows, y across them, z up.
class Trajectory {
 public:
  Trajectory(const SimKnobs& knobs, int session, uint64_t seed);

  double duration_s() const { return duration_s_; }
  geometry::Pose WorldFromBody(double t) const;

  struct Kinematics {
    geometry::Pose world_from_body;
    Eigen::Vector3d velocity_world;
    Eigen::Vector3d acceleration_world;
    Eigen::Vector3d angular_velocity_body;
  };
  Kinematics KinematicsAt(double t) const;

 private:
  struct Segment {
    enum class Kind { kLine, kArc, kTurn } kind;
    Eigen::Vector2d a, b;  // line ends; arc centre in a; turn position in a
    double radius = 0, angle0 = 0, angle1 = 0;
    double yaw0 = 0, yaw1 = 0;
    double length = 0;
  };
  void AddLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double yaw);
  void AddArc(const Eigen::Vector2d& centre, double radius, double angle0, double angle1);
  void AddTurn(const Eigen::Vector2d& at, double yaw0, double yaw1);
  double ArcLengthAt(double t) const;
  void PathAt(double s, Eigen::Vector2d& position, double& yaw) const;

  std::vector<Segment> segments_;
  double total_length_ = 0.0;
  double duration_s_ = 0.0;
  double speed_ = 0.75;
  double speed_var_ = 0.0;
  double speed_omega_ = 0.0;
  double height_ = 1.5;
  double sway_m_ = 0.0;
  double sway_rad_ = 0.0;
  double heading_offset_ = 0.0;
  double phase_[6] = {0, 0, 0, 0, 0, 0};
};

}  // namespace orchard::sim
