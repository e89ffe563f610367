#include "trajectory.h"

#include <algorithm>
#include <cmath>

#include "random.h"

namespace orchard::sim {

using geometry::Pose;

Trajectory::Trajectory(const SimKnobs& knobs, int session, uint64_t seed) {
  Rng rng(HashKey(seed, 0x7a1ec, static_cast<uint64_t>(session)));
  speed_ = knobs.walk_speed_mps;
  speed_var_ = knobs.walk_speed_var_mps;
  speed_omega_ = 2.0 * M_PI / rng.Uniform(6.0, 10.0);
  height_ = knobs.sensor_height_m + rng.Uniform(-0.05, 0.05);
  sway_m_ = knobs.sway_m;
  sway_rad_ = knobs.sway_deg * M_PI / 180.0;
  heading_offset_ = rng.Normal(0.0, knobs.heading_offset_deg) * M_PI / 180.0;
  for (double& phase : phase_) phase = rng.Uniform(0.0, 2.0 * M_PI);

  const double d = std::max(
      knobs.canopy_radius_m + 0.3,
      knobs.lane_distance_m + rng.Uniform(-knobs.lane_distance_var_m, knobs.lane_distance_var_m));
  const double x_start = -0.5 * knobs.tree_spacing_m - knobs.row_end_margin_m;
  const double x_end = (knobs.trees_per_row - 0.5) * knobs.tree_spacing_m + knobs.row_end_margin_m;
  const double first_x = x_start + rng.Uniform(-knobs.start_offset_m, knobs.start_offset_m);
  const int rows = static_cast<int>(knobs.rows);
  double yaw = M_PI / 2.0;
  for (int r = 0; r < rows; ++r) {
    const double y = r * knobs.row_spacing_m;
    const Eigen::Vector2d south_start(r == 0 ? first_x : x_start, y - d);
    if (r > 0) {
      const Eigen::Vector2d from(x_start, y - knobs.row_spacing_m + d);
      AddTurn(from, yaw, yaw - M_PI);
      yaw -= M_PI;
      if ((south_start - from).norm() > 1e-6) AddLine(from, south_start, yaw);
    }
    AddLine(south_start, {x_end, y - d}, yaw);
    AddArc({x_end, y}, d, -M_PI / 2.0, M_PI / 2.0);
    yaw += M_PI;
    AddLine({x_end, y + d}, {x_start, y + d}, yaw);
  }
  // Solve ArcLengthAt(T) = total length; the arc length is increasing in t.
  double lo = 0.0;
  double hi = total_length_ / (speed_ - speed_var_) + 1.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (ArcLengthAt(mid) < total_length_ ? lo : hi) = mid;
  }
  duration_s_ = hi;
}

void Trajectory::AddLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double yaw) {
  Segment s{Segment::Kind::kLine, a, b};
  s.yaw0 = s.yaw1 = yaw;
  s.length = (b - a).norm();
  total_length_ += s.length;
  segments_.push_back(s);
}

void Trajectory::AddArc(const Eigen::Vector2d& centre, double radius, double angle0,
                        double angle1) {
  Segment s{Segment::Kind::kArc, centre, centre};
  s.radius = radius;
  s.angle0 = angle0;
  s.angle1 = angle1;
  s.length = radius * std::abs(angle1 - angle0);
  total_length_ += s.length;
  segments_.push_back(s);
}

void Trajectory::AddTurn(const Eigen::Vector2d& at, double yaw0, double yaw1) {
  Segment s{Segment::Kind::kTurn, at, at};
  s.yaw0 = yaw0;
  s.yaw1 = yaw1;
  s.length = 0.6 * std::abs(yaw1 - yaw0);  // turning in place takes time like walking
  total_length_ += s.length;
  segments_.push_back(s);
}

double Trajectory::ArcLengthAt(double t) const {
  return speed_ * t + speed_var_ / speed_omega_ * (1.0 - std::cos(speed_omega_ * t));
}

void Trajectory::PathAt(double s, Eigen::Vector2d& position, double& yaw) const {
  s = std::clamp(s, 0.0, total_length_);
  for (size_t i = 0; i < segments_.size(); ++i) {
    const Segment& seg = segments_[i];
    if (s > seg.length && i + 1 < segments_.size()) {
      s -= seg.length;
      continue;
    }
    const double u = seg.length > 0.0 ? std::clamp(s / seg.length, 0.0, 1.0) : 1.0;
    switch (seg.kind) {
      case Segment::Kind::kLine:
        position = seg.a + u * (seg.b - seg.a);
        yaw = seg.yaw0;
        return;
      case Segment::Kind::kArc: {
        const double angle = seg.angle0 + u * (seg.angle1 - seg.angle0);
        position = seg.a + seg.radius * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        yaw = angle + M_PI;
        return;
      }
      case Segment::Kind::kTurn: {
        const double smooth = u * u * (3.0 - 2.0 * u);
        position = seg.a;
        yaw = seg.yaw0 + smooth * (seg.yaw1 - seg.yaw0);
        return;
      }
    }
  }
}

Pose Trajectory::WorldFromBody(double t) const {
  Eigen::Vector2d xy;
  double yaw = 0.0;
  PathAt(ArcLengthAt(t), xy, yaw);
  const Eigen::Vector3d facing(std::cos(yaw), std::sin(yaw), 0.0);
  const double two_pi = 2.0 * M_PI;
  const Eigen::Vector3d position =
      Eigen::Vector3d(xy.x(), xy.y(), height_) +
      sway_m_ * std::sin(two_pi * 0.9 * t + phase_[0]) * facing +
      Eigen::Vector3d(0, 0, 0.5 * sway_m_ * std::sin(two_pi * 1.8 * t + phase_[1]));
  const double roll = sway_rad_ * std::sin(two_pi * 0.5 * t + phase_[2]);
  const double pitch = sway_rad_ * std::sin(two_pi * 0.7 * t + phase_[3]);
  const double yaw_sway = 0.5 * sway_rad_ * std::sin(two_pi * 0.3 * t + phase_[4]);
  return geometry::MakePoseXyzRpy(position, roll, pitch, yaw + heading_offset_ + yaw_sway);
}

Trajectory::Kinematics Trajectory::KinematicsAt(double t) const {
  constexpr double h = 1e-3;
  const Pose before = WorldFromBody(t - h);
  const Pose now = WorldFromBody(t);
  const Pose after = WorldFromBody(t + h);
  Kinematics k;
  k.world_from_body = now;
  k.velocity_world = (after.translation() - before.translation()) / (2.0 * h);
  k.acceleration_world =
      (after.translation() - 2.0 * now.translation() + before.translation()) / (h * h);
  const Eigen::AngleAxisd delta(before.linear().transpose() * after.linear());
  k.angular_velocity_body = delta.axis() * delta.angle() / (2.0 * h);
  return k;
}

}  // namespace orchard::sim
