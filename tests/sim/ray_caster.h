#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "scene.h"

namespace orchard::sim {

struct Hit {
  double t = std::numeric_limits<double>::infinity();
  Material material = Material::kNone;
  int index = -1;  // sphere, disc or cylinder index in the scene; -1 for ground and sky
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // unit, facing the ray
};

// First surface along a ray: the scene's primitives in a uniform grid, plus the ground plane.
class RayCaster {
 public:
  RayCaster(const Scene& scene, const Eigen::Vector3d& bounds_min,
            const Eigen::Vector3d& bounds_max, double cell_m = 0.075);

  // `direction` must be unit; hits at t in (t_min, t_max].
  Hit Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double t_min = 1e-6,
           double t_max = std::numeric_limits<double>::infinity()) const;

  const Scene& scene() const { return scene_; }

 private:
  void Insert(uint32_t item, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, bool count_only);
  void ComputeEmptyDistance();
  bool TestItem(uint32_t item, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
                Hit& best) const;

  const Scene& scene_;
  Eigen::Vector3d min_;
  Eigen::Vector3d max_;
  double cell_;
  Eigen::Vector3i dims_;
  std::vector<uint32_t> cell_start_;
  std::vector<uint32_t> items_;
  std::vector<uint8_t> empty_distance_;  // Chebyshev distance (cells) to the nearest item
};

}  // namespace orchard::sim
