#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "sizing/sizing_options.h"

namespace orchard::sizing {

struct SphereFit {
  bool valid = false;
  std::string failure;  // why not valid
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double diameter_m = 0.0;
  // The largest of the bootstrap spread over the inliers, the linearised sigma
  // (rms^2 (J^T J)^-1) and the residual RMS.
  double diameter_sigma_m = 0.0;
  double center_sigma_m = 0.0;
  double rms_m = 0.0;  // RMS radial residual of the inliers
  int points = 0;
  int inliers = 0;
};

// RANSAC (PCL SampleConsensusModelSphere, radius limited to the options' diameters), then an
// iteratively reweighted (Huber) Gauss-Newton refinement of centre and radius on the inliers,
// radius clamped to the limits, and a bootstrap of that refinement for the sigmas. Points on
// a small cap with centimetre noise constrain the radius poorly: the sigmas say how poorly,
// and a fit with diameter_sigma_m > max_sphere_sigma_m, an inlier fraction below
// min_inlier_fraction, or a radius at a limit is not valid.
SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points, const SizingOptions& options);

}  // namespace orchard::sizing
