#pragma once

// Whether two point sets are one fruit: the union's sphere fit (FitSphere) is valid, no larger
// than a limit, fits no worse than a limit, and holds most points of each set. Pieces of one
// fruit that a segmenter split pass; of two fruits side by side, a sphere of fruit size holds
// one fruit's points and few of the other's, and a sphere through both is too large or fits
// badly.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sizing/sizing_options.h"
#include "sizing/sphere_fit.h"

namespace orchard::sizing {

struct OneSphereLimits {
  double max_diameter_m = 0.0;
  double max_rms_m = 0.0;
  double min_inlier_fraction = 0.5;  // of each set, within the fit's RANSAC threshold
};

struct OneSphereResult {
  bool one = false;
  std::string reason;  // why not
  SphereFit fit;
  double share_a = 0.0, share_b = 0.0;  // of each set on the union's sphere
};

OneSphereResult TestOneSphere(const std::vector<Eigen::Vector3d>& a,
                              const std::vector<Eigen::Vector3d>& b, const OneSphereLimits& limits,
                              const SizingOptions& options);

}  // namespace orchard::sizing
