#pragma once

#include <string>

#include "absl/status/status.h"

namespace orchard::refinement {

// Options of the bounded reprojection refinement (METHOD.md B6).
//
// Gauge: with both fruit positions and camera poses free, a rigid motion (and a scale) of the
// whole scene leaves every reprojection unchanged, so the problem has no unique minimum. The
// box bounds on the positions only limit that drift; the pose prior residuals pin each pose to
// its odometry value and fix the gauge. Prior residuals are `delta / sigma * pixel_sigma_px`,
// i.e. in the same pixel units as the reprojection residuals of an observation with noise
// `pixel_sigma_px`.
struct RefineOptions {
  bool enabled = true;
  // Box half-width d: X_j0 - d <= X_j <= X_j0 + d per coordinate (metres). 0 fixes positions.
  double position_bound_m = 0.05;
  // "none" (squared), "huber", "cauchy" or "soft_l1", with scale in pixels.
  std::string loss = "huber";
  double loss_scale_px = 2.0;
  bool refine_poses = true;
  // Pose prior: camera-frame rotation vector and translation away from odometry.
  double pose_prior_rotation_sigma_rad = 0.005;
  double pose_prior_translation_sigma_m = 0.02;
  // The pixel noise that converts the prior to pixel units.
  double pixel_sigma_px = 1.0;
  // Fruits with fewer usable observations keep X_j0 and add no residuals (their position
  // is unobservable along the viewing ray).
  int min_observations_per_fruit = 2;
  // Observations at a camera depth below this are dropped (behind or at the camera).
  double min_depth_m = 0.05;
  int max_iterations = 50;
  int num_threads = 1;

  absl::Status Validate() const;
};

}  // namespace orchard::refinement
