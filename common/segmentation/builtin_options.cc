#include "segmentation/builtin_options.h"

namespace orchard::segmentation {

absl::Status BuiltinOptions::Validate() const {
  const auto hue = [](int h) { return h >= 0 && h <= 180; };
  if (!(work_scale > 0.05 && work_scale <= 1.0)) {
    return absl::InvalidArgumentError("builtin work_scale must be in (0.05, 1]");
  }
  if (!hue(red_hue_low) || !hue(red_hue_high) || !hue(green_hue_high) || !hue(reference_leaf_hue)) {
    return absl::InvalidArgumentError("builtin hues must be in [0, 180]");
  }
  if (red_hue_high >= green_hue_high || green_hue_high >= red_hue_low) {
    return absl::InvalidArgumentError(
        "builtin hues must satisfy red_hue_high < green_hue_high < red_hue_low");
  }
  if (max_hue_shift < 0) return absl::InvalidArgumentError("builtin max_hue_shift must be >= 0");
  const auto level = [](int v) { return v >= 0 && v <= 255; };
  if (!level(red_min_saturation) || !level(green_min_saturation) || !level(min_value) ||
      !level(grow_min_saturation)) {
    return absl::InvalidArgumentError("builtin saturations and min_value must be in [0, 255]");
  }
  if (morph_size < 1 || morph_size % 2 == 0 || morph_size > 15) {
    return absl::InvalidArgumentError("builtin morph_size must be an odd number in [1, 15]");
  }
  if (!(min_radius_px > 0.0))
    return absl::InvalidArgumentError("builtin min_radius_px must be > 0");
  if (!(peak_merge_ratio >= 0.0 && peak_merge_ratio <= 2.0)) {
    return absl::InvalidArgumentError("builtin peak_merge_ratio must be in [0, 2]");
  }
  if (!(max_area_to_disc >= 1.0)) {
    return absl::InvalidArgumentError("builtin max_area_to_disc must be >= 1");
  }
  if (!(min_circle_fill >= 0.0 && min_circle_fill <= 1.0)) {
    return absl::InvalidArgumentError("builtin min_circle_fill must be in [0, 1]");
  }
  if (!(trim_radius_fraction >= 0.0 && trim_radius_fraction <= 1.0)) {
    return absl::InvalidArgumentError("builtin trim_radius_fraction must be in [0, 1]");
  }
  if (!(fragment_max_radius_px >= 0.0) || !(fragment_reach >= 0.0) ||
      !(fragment_size_ratio >= 1.0) || !(fragment_image_ratio >= 0.0)) {
    return absl::InvalidArgumentError(
        "builtin fragment_max_radius_px, fragment_reach and fragment_image_ratio must be >= 0, "
        "fragment_size_ratio >= 1");
  }
  if (!(round_min_fill >= 0.0) || !(round_min_shading >= 0.0)) {
    return absl::InvalidArgumentError("builtin round_min_fill and round_min_shading must be >= 0");
  }
  if (!(min_shading >= 0.0)) return absl::InvalidArgumentError("builtin min_shading must be >= 0");
  return absl::OkStatus();
}

}  // namespace orchard::segmentation
