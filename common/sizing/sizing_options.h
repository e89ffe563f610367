#pragma once

#include <cstdint>

#include "absl/status/status.h"

namespace orchard::sizing {

// Options of the fruit size estimate (METHOD.md B8).
struct SizingOptions {
  double min_diameter_m = 0.015;
  double max_diameter_m = 0.12;

  // (a) Sphere fit on the gated points of all observations (deduplicated, at most max_points).
  int min_points_sphere = 12;
  int max_points = 1500;
  double ransac_threshold_m = 0.02;  // about twice the LiDAR range noise
  int ransac_max_iterations = 500;
  double min_inlier_fraction = 0.5;
  double huber_scale_m = 0.01;  // robust loss of the least-squares refinement
  int bootstrap_samples = 40;   // resamples of the inliers for the diameter's sigma
  // (ours) Start the robust refinement from an algebraic least-squares sphere on all points
  // instead of RANSAC's best sample: a start that moves continuously with the points. RANSAC
  // stays the fallback when the algebraic sphere is out of the radius limits. Left off: on
  // tuning row 404 it gave the same counts and a size MAE of 0.34 against 0.33 cm. Between the
  // packet and point-cloud bags of that row, the median diameter change of one fruit went
  // 0.1-1.0 -> 0.0-0.3 mm, but 18 against 22 fruits still moved by more than 5 mm.
  bool sphere_algebraic_start = false;
  // A fit whose bootstrap diameter sigma exceeds this is not used.
  double max_sphere_sigma_m = 0.02;

  // (b) Mask extent x depth / focal length, per observation with points.
  double mask_percentile = 0.8;  // robust upper statistic: occlusion only shrinks masks
  double mask_boundary_noise_px = 1.0;
  int mask_min_area_px = 20;
  int mask_border_margin_px = 1;  // masks this close to the image border are truncated: skipped
  // Relative sigma of a mask estimate from fewer than 3 observations (unknown occlusion).
  double mask_few_observations_relative_sigma = 0.15;

  // Both valid and within this many combined sigmas: inverse-variance mean ("combined").
  // Otherwise the mask estimate, with its sigma widened to half the disagreement.
  double consistency_sigmas = 2.5;

  // The gated points lie on the visible cap. A scanner samples it uniformly in projected area
  // (density ~ cos(theta) on the surface), so the points' mean depth is 2/3 r in front of the
  // centre (integral of cos^2 over integral of cos on the hemisphere); grazing-angle loss
  // pushes it towards r. The same factor turns the median point depth into the centre's depth
  // in (b).
  double center_offset_factor = 2.0 / 3.0;
  // The sphere centre is the fruit centre only when the fit's diameter sigma is below this:
  // a noisy cap's fit is biased small and its centre towards the camera (sizing_test), so
  // at 1 cm range noise the pushed centroid is used.
  double max_center_sigma_m = 0.003;

  uint64_t seed = 1;

  absl::Status Validate() const;
};

}  // namespace orchard::sizing
