#pragma once

#include <Eigen/Core>
#include <vector>

#include "orchard_model.h"

namespace orchard::sim {

struct Sphere {
  Eigen::Vector3d center;
  double radius;
  int fruit;  // index into OrchardModel::fruits
};

struct Disc {
  Eigen::Vector3d center;
  Eigen::Vector3d normal;
  double radius;
  int leaf;  // index into OrchardModel::leaves
};

struct Cylinder {
  Eigen::Vector3d a;
  Eigen::Vector3d axis;  // unit, from a towards the other end
  double length;
  double radius;
  Material material;
};

// What one session's rays can hit, besides the ground plane z = 0.
struct Scene {
  std::vector<Sphere> spheres;
  std::vector<Disc> discs;
  std::vector<Cylinder> cylinders;
};

}  // namespace orchard::sim
