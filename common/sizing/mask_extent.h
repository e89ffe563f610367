#pragma once

#include <optional>
#include <string>
#include <vector>

#include "fusion/observation.h"
#include "geometry/camera_model.h"
#include "sizing/sizing_options.h"

namespace orchard::sizing {

// Diameter from one mask: the box extent at the mask centroid, undistorted to normalised
// coordinates, with the off-axis stretch of a sphere's silhouette removed (x extent over
// sqrt(1 + x0^2), y extent over sqrt(1 + y0^2) at the centroid's normalised (x0, y0)), the
// larger of the two, times the depth of the centre (median point depth + factor * radius).
// nullopt when the observation has no depth, is below the minimum area, or touches the border.
std::optional<double> MaskDiameter(const fusion::Observation& observation,
                                   const geometry::CameraModel& camera,
                                   const SizingOptions& options);

struct MaskEstimate {
  bool valid = false;
  std::string failure;
  double diameter_m = 0.0;
  double sigma_m = 0.0;
  int observations = 0;  // with a usable mask
  std::vector<double> per_observation_m;
};

// Occlusion only shrinks masks, so the estimate is a high percentile q of the per-observation
// diameters, less the share of it that boundary noise alone gives (Phi^-1(q) times the
// extent's noise, sqrt(2) * noise_px at the median depth). Its sigma: the bootstrap spread of that
// percentile over the observations, in quadrature with the boundary noise (sqrt(2) * noise_px at
// the median depth); with fewer than 3 observations at least mask_few_observations_relative_sigma
// of the diameter.
MaskEstimate EstimateFromMasks(const std::vector<fusion::Observation>& observations,
                               const geometry::CameraModel& camera, const SizingOptions& options);

}  // namespace orchard::sizing
