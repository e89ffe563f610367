#pragma once

// A synthetic walk for LiDAR registration tests: along one side of a row of trunks, round its
// end and back, with a walking person's sway; and a 32 x 360 LiDAR that sees the scene from the
// true poses, its columns sweeping over the scan period.

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "fusion/sensor_data.h"
#include "geometry/pose.h"

namespace orchard::fusion::synthetic_walk {

constexpr double kPi = 3.14159265358979323846;
constexpr double kSpeed = 1.0;       // m/s
constexpr double kRowLength = 14.0;  // the straight passes, x from -1 to 13
constexpr double kLane = 1.75;       // y of the passes
constexpr double kScanPeriod = 0.1;

// The walk: along y = -kLane (+x, facing +y), a half circle around the row end (facing its
// centre), back along y = +kLane (-x, facing -y).
inline geometry::Pose TruthPose(double t) {
  const double s = kSpeed * t;
  const double arc = kPi * kLane;
  Eigen::Vector3d position;
  double yaw = 0.0;
  if (s < kRowLength) {
    position = {-1.0 + s, -kLane, 1.2};
    yaw = kPi / 2;
  } else if (s < kRowLength + arc) {
    const double a = -kPi / 2 + (s - kRowLength) / kLane;
    position = {13.0 + kLane * std::cos(a), kLane * std::sin(a), 1.2};
    yaw = a + kPi;
  } else {
    position = {13.0 - (s - kRowLength - arc), kLane, 1.2};
    yaw = -kPi / 2;
  }
  // A little sway, as a walking person.
  return geometry::MakePoseXyzRpy(position + Eigen::Vector3d(0, 0, 0.02 * std::sin(11.0 * t)),
                                  0.02 * std::sin(3.0 * t), 0.015 * std::sin(4.0 * t),
                                  yaw + 0.03 * std::sin(2.0 * t));
}

inline double WalkDuration() { return (2 * kRowLength + kPi * kLane) / kSpeed; }

// kWalls: ground z = 0, a row of trunks (y = 0, every metre), posts, two walls along the row
// at y = +-8 with bumps, and a wall across at x = 20. kRowOnly: the ground and the trunks, so
// that the two passes see opposite halves of the same trunks and nothing else in common.
enum class Scene { kWalls, kRowOnly };

inline double CastRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Scene scene) {
  double best = std::numeric_limits<double>::infinity();
  if (d.z() < -1e-9) best = std::min(best, -o.z() / d.z());
  auto plane = [&](int axis, double value, double lo, double hi) {
    if (std::abs(d[axis]) < 1e-9) return;
    const double t = (value - o[axis]) / d[axis];
    if (t <= 0 || t >= best) return;
    const Eigen::Vector3d p = o + t * d;
    if (p.z() < 0 || p.z() > hi) return;
    if (axis == 1 && (p.x() < -6 || p.x() > 20)) return;
    if (axis == 0 && std::abs(p.y()) > 8) return;
    (void)lo;
    best = t;
  };
  if (scene == Scene::kWalls) {
    plane(1, 8.0, 0, 3.0);
    plane(1, -8.0, 0, 2.0);
    plane(0, 20.0, 0, 2.5);
  }
  auto cylinder = [&](double cx, double cy, double r, double height) {
    const double ox = o.x() - cx;
    const double oy = o.y() - cy;
    const double a = d.x() * d.x() + d.y() * d.y();
    if (a < 1e-12) return;
    const double b = 2 * (ox * d.x() + oy * d.y());
    const double c = ox * ox + oy * oy - r * r;
    const double disc = b * b - 4 * a * c;
    if (disc < 0) return;
    const double t = (-b - std::sqrt(disc)) / (2 * a);
    if (t <= 0 || t >= best) return;
    const double z = o.z() + t * d.z();
    if (z < 0 || z > height) return;
    best = t;
  };
  // kRowOnly: trunks of 5 cm radius, as the simulator's: both halves fit in one map voxel.
  for (int i = 0; i <= 12; ++i) cylinder(i, 0.0, scene == Scene::kWalls ? 0.08 : 0.05, 2.5);
  if (scene == Scene::kRowOnly) return best;
  for (int i = 0; i <= 12; i += 4) cylinder(i + 0.5, 0.0, 0.05, 3.0);
  // Bumps on the long walls (something to fix x along them).
  for (int i = -4; i <= 18; i += 3) {
    cylinder(i, 7.9, 0.3, 1.0 + 0.1 * (i % 5));
    cylinder(i + 1.5, -7.9, 0.25, 1.5);
  }
  return best;
}

// A 32 x 360 scan starting at `start`, columns sweeping over the scan period, as seen from the
// true poses.
inline LidarScan MakeScan(double start, Scene scene = Scene::kWalls) {
  LidarScan scan;
  scan.stamp_s = start;
  constexpr int kColumns = 360;
  constexpr int kBeams = 32;
  for (int c = 0; c < kColumns; ++c) {
    const double t = c * kScanPeriod / kColumns;
    const geometry::Pose pose = TruthPose(start + t);
    const double az = 2 * kPi * c / kColumns;
    for (int b = 0; b < kBeams; ++b) {
      const double el = (-30.0 + 50.0 * b / (kBeams - 1)) * kPi / 180.0;
      const Eigen::Vector3d dir_body(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                     std::sin(el));
      const Eigen::Vector3d dir = pose.linear() * dir_body;
      const double range = CastRay(pose.translation(), dir, scene);
      if (!(range < 30.0)) continue;
      scan.points.push_back((dir_body * range).cast<float>());
      scan.time_offset_s.push_back(static_cast<float>(t));
    }
  }
  return scan;
}

}  // namespace orchard::fusion::synthetic_walk
