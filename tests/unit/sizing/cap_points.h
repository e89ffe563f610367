#pragma once

// Simulated LiDAR points on a fruit's visible cap, for the sizing tests.

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <vector>

namespace orchard::sizing {

struct Fruit {
  Eigen::Vector3d center;
  double diameter;
};

// Scanner samples of the cap seen from `sensor`: uniform in projected area, directions up to
// max_angle from the axis (grazing loss), range noise along the ray.
inline std::vector<Eigen::Vector3f> CapPoints(const Fruit& fruit, const Eigen::Vector3d& sensor,
                                              int n, double noise, double max_angle,
                                              std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double r = 0.5 * fruit.diameter;
  const Eigen::Vector3d axis = (sensor - fruit.center).normalized();
  const Eigen::Vector3d e1 = axis.unitOrthogonal(), e2 = axis.cross(e1);
  const double max_rho = std::sin(max_angle);
  std::vector<Eigen::Vector3f> points;
  while (static_cast<int>(points.size()) < n) {
    const double a = 2.0 * u(rng) - 1.0, b = 2.0 * u(rng) - 1.0;
    if (a * a + b * b > max_rho * max_rho) continue;
    const Eigen::Vector3d surface =
        fruit.center + r * (a * e1 + b * e2 + std::sqrt(1.0 - a * a - b * b) * axis);
    const Eigen::Vector3d ray = (surface - sensor).normalized();
    points.push_back((surface + noise * gauss(rng) * ray).cast<float>());
  }
  return points;
}

}  // namespace orchard::sizing
