#pragma once

// Least-squares rigid transform (rotation + translation, no scale) between paired points:
// Kabsch/Umeyama through Eigen::umeyama.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "absl/status/statusor.h"

namespace orchard::metrics {

struct RigidFit {
  // Minimises sum_i |target_i - target_from_source * source_i|^2.
  Eigen::Isometry3d target_from_source = Eigen::Isometry3d::Identity();
  int pairs = 0;
  // False when the source points are too close to a point or a line to fix a rotation: the
  // fit is then the translation between the centroids.
  bool rotation_fitted = false;
  double rms_m = 0.0;  // residual after the fit
};

// `source` and `target` are paired by index and must have the same, non-zero size. The rotation
// is fitted only when the second principal spread (standard deviation) of the source points is at
// least `min_spread_m`.
absl::StatusOr<RigidFit> FitRigidTransform(const std::vector<Eigen::Vector3d>& source,
                                           const std::vector<Eigen::Vector3d>& target,
                                           double min_spread_m);

}  // namespace orchard::metrics
