#include "localize/localize_options.h"

#include <cmath>

#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"

namespace orchard::localize {
namespace {

absl::Status Prefixed(const std::string& prefix, const absl::Status& s) {
  if (s.ok()) return s;
  return absl::Status(s.code(), absl::StrCat(prefix, ": ", s.message()));
}

}  // namespace

absl::Status TreeOptions::Validate() const {
  ORCHARD_RETURN_IF_ERROR(assign.Validate());
  ORCHARD_RETURN_IF_ERROR(trunks.Validate());
  ORCHARD_RETURN_IF_ERROR(layout.Validate());
  ORCHARD_RETURN_IF_ERROR(align.Validate());
  if (!(gps_search_m >= 0.0)) return absl::InvalidArgumentError("gps_search_m must be >= 0");
  if (max_shift_trees < 0) return absl::InvalidArgumentError("max_shift_trees must be >= 0");
  return absl::OkStatus();
}

absl::Status PipelineOptions::Validate() const {
  if (threads < 1 || threads > 64) return absl::InvalidArgumentError("threads must be in 1..64");
  if (bag_readers < 1 || bag_readers > 16) {
    return absl::InvalidArgumentError("bag_readers must be in 1..16");
  }
  if (!(max_point_range_m > 0)) return absl::InvalidArgumentError("max_point_range_m must be > 0");
  if (!(map_voxel_m > 0)) return absl::InvalidArgumentError("map_voxel_m must be > 0");
  if (!(map_max_range_m > 0)) return absl::InvalidArgumentError("map_max_range_m must be > 0");
  if (map_every_n_scans < 1) return absl::InvalidArgumentError("map_every_n_scans must be >= 1");
  if (!(max_turn_rate_dps >= 0.0)) {
    return absl::InvalidArgumentError("max_turn_rate_dps must be >= 0");
  }
  if (position != "center" && position != "centroid") {
    return absl::InvalidArgumentError("position must be \"center\" or \"centroid\"");
  }
  if (!(min_visible_fraction >= 0.0 && min_visible_fraction <= 1.0)) {
    return absl::InvalidArgumentError("min_visible_fraction must be in [0, 1]");
  }
  if (min_visible_frames < 0) return absl::InvalidArgumentError("min_visible_frames must be >= 0");
  if (visible_filled_gap_frames < 0) {
    return absl::InvalidArgumentError("visible_filled_gap_frames must be >= 0");
  }
  if (!(visible_diameter_floor >= 0.0 && visible_diameter_floor <= 2.0)) {
    return absl::InvalidArgumentError("visible_diameter_floor must be in [0, 2]");
  }
  return absl::OkStatus();
}

absl::Status LocalizeOptions::Validate() const {
  if (segmentation.backend != "masks") {
    ORCHARD_RETURN_IF_ERROR(Prefixed("segmentation", segmentation.Validate()));
  } else if (segmentation.min_area_px < 0) {
    return absl::InvalidArgumentError("segmentation: min_area_px must be >= 0");
  }
  ORCHARD_RETURN_IF_ERROR(Prefixed("window", window.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("pose_correction", pose_correction.Validate()));
  if (odometry_source != "topic" && odometry_source != "lidar") {
    return absl::InvalidArgumentError(absl::StrCat(
        "odometry.source must be \"topic\" or \"lidar\", got \"", odometry_source, "\""));
  }
  ORCHARD_RETURN_IF_ERROR(Prefixed("odometry.lidar", lidar_odometry.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("fusion", fusion.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("extrinsic_check", extrinsic_check.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("tracking", tracking.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("count", count.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("refinement", refinement.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("reid", EffectiveReid().Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("sphere_merge", EffectiveSphereMerge().Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("fragment_merge", fragment_merge.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("sizing", sizing.Validate()));
  ORCHARD_RETURN_IF_ERROR(Prefixed("trees", trees.Validate()));
  ORCHARD_RETURN_IF_ERROR(georeference.Validate());
  ORCHARD_RETURN_IF_ERROR(Prefixed("pipeline", pipeline.Validate()));
  for (double t : {rig.camera_turn_x_deg, rig.camera_turn_y_deg, rig.camera_turn_z_deg}) {
    if (!(std::abs(t) <= 5.0)) {
      return absl::InvalidArgumentError("rig: camera_turn_*_deg must be within +-5");
    }
  }
  for (double s : {rig.camera_shift_x_m, rig.camera_shift_y_m, rig.camera_shift_z_m}) {
    if (!(std::abs(s) <= 0.2)) {
      return absl::InvalidArgumentError("rig: camera_shift_*_m must be within +-0.2");
    }
  }
  if (!(std::abs(rig.camera_time_offset_s) <= 1.0)) {
    return absl::InvalidArgumentError("rig: camera_time_offset_s must be within +-1 s");
  }
  if (!(missed_frames.fill_from_miss_rate >= 0.0 && missed_frames.fill_from_miss_rate <= 1.0) ||
      !(missed_frames.more_visible_below_miss_rate >= 0.0 &&
        missed_frames.more_visible_below_miss_rate <= 1.0) ||
      missed_frames.min_observations < 2 || missed_frames.filled_gap_frames < 1 ||
      missed_frames.min_steps < 0) {
    return absl::InvalidArgumentError(
        "missed_frames.fill_from_miss_rate and more_visible_below_miss_rate must be in [0, 1], "
        "min_observations >= 2, "
        "filled_gap_frames >= 1, min_steps >= 0");
  }
  if (!(small_fruit.max_session_diameter_m >= 0.0) || small_fruit.min_total_frames < 0 ||
      small_fruit.min_visible_frames < 0 || small_fruit.filled_gap_frames < 0) {
    return absl::InvalidArgumentError(
        "small_fruit: max_session_diameter_m, min_total_frames, min_visible_frames and "
        "filled_gap_frames must be >= 0");
  }
  return absl::OkStatus();
}

tracking::SphereMergeOptions LocalizeOptions::EffectiveSphereMerge(double frame_rate_hz) const {
  tracking::SphereMergeOptions m = sphere_merge;
  if (m.max_shared_distance_fraction == kAutoSharedDistance) {
    m.max_shared_distance_fraction = segmentation.backend == "builtin" ? 0.6 : 0.4;
  }
  if (m.one_sphere_reach_fraction == kAutoOneSphereReach) {
    // 1 % of slack: a 5 Hz camera's measured rate scatters around 5.
    const bool fast =
        count.reference_rate_hz > 0.0 && frame_rate_hz > 1.01 * count.reference_rate_hz;
    m.one_sphere_reach_fraction = segmentation.backend == "builtin" && fast ? 1.0 : 0.0;
  }
  return m;
}

tracking::ReidOptions LocalizeOptions::EffectiveReid() const {
  tracking::ReidOptions r = reid;
  if (r.views_per_side == kAutoReidViews)
    r.views_per_side = segmentation.backend == "builtin" ? 2 : 3;
  return r;
}

}  // namespace orchard::localize
