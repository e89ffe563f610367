#include "refinement/refine_options.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace orchard::refinement {
namespace {

bool Positive(double value) { return std::isfinite(value) && value > 0.0; }

}  // namespace

absl::Status RefineOptions::Validate() const {
  if (!std::isfinite(position_bound_m) || position_bound_m < 0.0) {
    return absl::InvalidArgumentError("position_bound_m must be finite and >= 0");
  }
  if (loss != "none" && loss != "huber" && loss != "cauchy" && loss != "soft_l1") {
    return absl::InvalidArgumentError(
        absl::StrCat("loss must be none, huber, cauchy or soft_l1, got '", loss, "'"));
  }
  if (!Positive(loss_scale_px)) return absl::InvalidArgumentError("loss_scale_px must be > 0");
  if (!Positive(pose_prior_rotation_sigma_rad) || !Positive(pose_prior_translation_sigma_m)) {
    return absl::InvalidArgumentError("pose prior sigmas must be > 0");
  }
  if (!Positive(pixel_sigma_px)) return absl::InvalidArgumentError("pixel_sigma_px must be > 0");
  if (min_observations_per_fruit < 1) {
    return absl::InvalidArgumentError("min_observations_per_fruit must be >= 1");
  }
  if (!std::isfinite(min_depth_m) || min_depth_m <= 0.0) {
    return absl::InvalidArgumentError("min_depth_m must be > 0");
  }
  if (max_iterations < 0) return absl::InvalidArgumentError("max_iterations must be >= 0");
  if (num_threads < 1) return absl::InvalidArgumentError("num_threads must be >= 1");
  return absl::OkStatus();
}

}  // namespace orchard::refinement
