#include "sizing/sizing_options.h"

#include <cmath>

namespace orchard::sizing {
namespace {

bool Positive(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

absl::Status SizingOptions::Validate() const {
  if (!Positive(min_diameter_m) || !Positive(max_diameter_m) || min_diameter_m >= max_diameter_m) {
    return absl::InvalidArgumentError("need 0 < min_diameter_m < max_diameter_m");
  }
  if (min_points_sphere < 4) return absl::InvalidArgumentError("min_points_sphere must be >= 4");
  if (max_points < min_points_sphere) {
    return absl::InvalidArgumentError("max_points must be >= min_points_sphere");
  }
  if (!Positive(ransac_threshold_m) || ransac_max_iterations < 1) {
    return absl::InvalidArgumentError("RANSAC threshold and iterations must be positive");
  }
  if (!(min_inlier_fraction > 0.0 && min_inlier_fraction <= 1.0)) {
    return absl::InvalidArgumentError("min_inlier_fraction must be in (0, 1]");
  }
  if (!Positive(huber_scale_m)) return absl::InvalidArgumentError("huber_scale_m must be > 0");
  if (bootstrap_samples < 2) return absl::InvalidArgumentError("bootstrap_samples must be >= 2");
  if (!Positive(max_sphere_sigma_m) || !Positive(max_center_sigma_m)) {
    return absl::InvalidArgumentError("sphere sigma limits must be > 0");
  }
  if (!(mask_percentile >= 0.0 && mask_percentile <= 1.0)) {
    return absl::InvalidArgumentError("mask_percentile must be in [0, 1]");
  }
  if (!std::isfinite(mask_boundary_noise_px) || mask_boundary_noise_px < 0.0 ||
      mask_min_area_px < 1 || mask_border_margin_px < 0) {
    return absl::InvalidArgumentError("mask noise, minimum area and border margin are invalid");
  }
  if (!Positive(mask_few_observations_relative_sigma) || !Positive(consistency_sigmas)) {
    return absl::InvalidArgumentError("relative sigma and consistency_sigmas must be > 0");
  }
  if (!(center_offset_factor >= 0.0 && center_offset_factor <= 1.0)) {
    return absl::InvalidArgumentError("center_offset_factor must be in [0, 1]");
  }
  return absl::OkStatus();
}

}  // namespace orchard::sizing
