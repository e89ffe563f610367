#include "knobs.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "absl/strings/str_cat.h"

namespace orchard::sim {

#define KNOB(field, unit, text) \
  { #field, unit, text, &SimKnobs::field }

const std::vector<KnobInfo>& KnobTable() {
  static const std::vector<KnobInfo> table = {
      KNOB(rows, "count", "tree rows"),
      KNOB(trees_per_row, "count", "trees in each row"),
      KNOB(sessions, "count", "field visits (dates from the real dataset's season)"),
      KNOB(tree_spacing_m, "m", "distance between trees in a row"),
      KNOB(row_spacing_m, "m", "distance between rows"),
      KNOB(canopy_radius_m, "m", "canopy radius at its widest (spindle shape)"),
      KNOB(canopy_top_m, "m", "canopy top height"),
      KNOB(canopy_base_m, "m", "lowest leaves"),
      KNOB(leaves_per_tree, "count", "leaf discs per tree at full density"),
      KNOB(leaf_radius_m, "m", "leaf disc radius"),
      KNOB(leaf_density_first, "fraction", "leaf density at the first session (1.0 at the last)"),
      KNOB(post_every_trees, "trees", "a trellis post every N trees (0: none)"),
      KNOB(wires, "bool", "trellis wires along the rows"),
      KNOB(fruits_per_tree_mean, "count", "fruits per tree, mean"),
      KNOB(fruits_per_tree_sigma, "count", "fruits per tree, standard deviation"),
      KNOB(cluster_fraction, "fraction", "fruits in touching clusters of 2-4"),
      KNOB(interior_fraction, "fraction", "fruits deep inside the canopy (rarely visible)"),
      KNOB(fruit_height_min_m, "m", "lowest fruit"),
      KNOB(fruit_height_max_m, "m", "highest fruit"),
      KNOB(growth_start_diameter_m, "m", "diameter at the start of the growth sigmoid"),
      KNOB(growth_final_diameter_m, "m", "final diameter, mean"),
      KNOB(growth_final_sigma_m, "m", "final diameter, standard deviation"),
      KNOB(growth_midpoint_doy, "day of year", "growth sigmoid midpoint, mean"),
      KNOB(growth_midpoint_sigma_days, "days", "growth midpoint spread between fruits"),
      KNOB(growth_tau_days, "days", "growth sigmoid time constant"),
      KNOB(color_change_doy, "day of year", "green->red colour change midpoint, mean"),
      KNOB(color_change_sigma_days, "days", "colour change spread between fruits"),
      KNOB(color_change_tau_days, "days", "colour change sigmoid time constant"),
      KNOB(sag_max_m, "m", "largest downward sag of a fully grown fruit"),
      KNOB(jitter_m, "m", "random displacement between sessions, per axis sigma"),
      KNOB(drop_rate, "fraction", "fruits dropping between two sessions, mean"),
      KNOB(drop_early_factor, "ratio", "drop rate of the first interval over the mean"),
      KNOB(appear_rate, "fraction", "fruits appearing late, per interval"),
      KNOB(walk_speed_mps, "m/s", "walking speed, mean"),
      KNOB(walk_speed_var_mps, "m/s", "walking speed oscillation amplitude"),
      KNOB(lane_distance_m, "m", "walking line to tree line distance"),
      KNOB(lane_distance_var_m, "m", "lane distance change between sessions"),
      KNOB(sensor_height_m, "m", "sensor height above ground"),
      KNOB(sway_m, "m", "body sway amplitude"),
      KNOB(sway_deg, "deg", "rotational sway amplitude"),
      KNOB(start_offset_m, "m", "start position spread between sessions (odometry frame)"),
      KNOB(heading_offset_deg, "deg", "rig heading offset spread between sessions"),
      KNOB(row_end_margin_m, "m", "walking beyond the row ends"),
      KNOB(lidar_columns, "count", "LiDAR columns per scan: 512, 1024 or 2048"),
      KNOB(lidar_rate_hz, "Hz", "LiDAR scan rate (10 or 20)"),
      KNOB(lidar_range_noise_m, "m", "LiDAR range noise sigma"),
      KNOB(lidar_dropout, "fraction", "LiDAR returns randomly lost"),
      KNOB(lidar_min_range_m, "m", "LiDAR blind range"),
      KNOB(lidar_max_range_m, "m", "LiDAR maximum range"),
      KNOB(lidar_packets, "0/1",
           "raw Ouster packets (ouster_ros/PacketMsg, RNG19_RFL8_SIG16_NIR16) on "
           "/ouster/lidar_packets instead of /ouster/points, and LEGACY IMU packets on "
           "/ouster/imu_packets instead of /ouster/imu"),
      KNOB(imu_rate_hz, "Hz", "IMU rate"),
      KNOB(imu_gyro_noise_rps, "rad/s", "gyro white noise sigma per sample"),
      KNOB(imu_accel_noise_mps2, "m/s^2", "accelerometer white noise sigma per sample"),
      KNOB(imu_gyro_bias_rps, "rad/s", "gyro bias sigma (constant per session)"),
      KNOB(imu_accel_bias_mps2, "m/s^2", "accelerometer bias sigma (constant per session)"),
      KNOB(camera_scale, "ratio", "image size over the real 2448x2048 (1 full, 0.5 half)"),
      KNOB(camera_rate_hz, "Hz", "camera frame rate"),
      KNOB(camera_bayer, "bool", "publish bayer_bggr8 instead of rgb8"),
      KNOB(camera_noise_dn, "DN", "image noise sigma (0-255 scale)"),
      KNOB(camera_exposure_ms, "ms", "exposure time (motion blur length)"),
      KNOB(camera_motion_blur, "bool", "blur images along the image motion during exposure"),
      KNOB(light_brightness_var, "fraction", "per-session brightness spread"),
      KNOB(light_white_balance_var, "fraction", "per-session white balance spread"),
      KNOB(light_shadow_strength, "fraction", "darkening inside and under the canopy"),
      KNOB(masks, "bool", "publish /fruit_masks"),
      KNOB(mask_miss_rate, "fraction", "visible fruits the detector misses per frame"),
      KNOB(mask_false_positive_rate, "fraction", "false detections per true detection"),
      KNOB(mask_merge_rate, "fraction", "touching visible fruit pairs merged into one mask"),
      KNOB(mask_leakage_px, "px", "mask boundary leakage onto leaves (max dilation)"),
      KNOB(mask_noise_px, "px", "mask boundary noise (random erosion)"),
      KNOB(mask_min_area_px, "px", "smallest mask the detector reports"),
      KNOB(odometry, "bool", "publish /Odometry"),
      KNOB(odom_drift_percent, "% of distance", "odometry position drift"),
      KNOB(odom_yaw_drift_deg_per_100m, "deg/100 m", "odometry heading drift"),
      KNOB(gps_rate_hz, "Hz", "GPS fix rate"),
      KNOB(gps_noise_m, "m", "GPS horizontal noise sigma (half of it vertically)"),
      KNOB(gps_origin_lat_deg, "deg", "latitude of the world origin"),
      KNOB(gps_origin_lon_deg, "deg", "longitude of the world origin"),
      KNOB(gps_origin_alt_m, "m", "altitude of the world origin"),
      KNOB(calib_rotation_error_deg, "deg", "error of the published extrinsic rotation"),
      KNOB(calib_translation_error_m, "m", "error of the published extrinsic translation"),
      KNOB(camera_stamp_offset_s, "s", "image stamps minus exposure times (calibration: 0)"),
      KNOB(gt_visible_fraction_min, "fraction", "visible part for a frame to count"),
      KNOB(gt_min_visible_px, "px", "visible pixels for a frame to count"),
      KNOB(gt_min_frames, "frames", "counted frames for a fruit to be observable"),
  };
  return table;
}

#undef KNOB

absl::Status SimKnobs::Validate() const {
  for (const KnobInfo& knob : KnobTable()) {
    if (!std::isfinite(this->*knob.field)) {
      return absl::InvalidArgumentError(absl::StrCat(knob.name, " must be finite"));
    }
  }
  if (rows < 1 || trees_per_row < 1 || sessions < 1) {
    return absl::InvalidArgumentError("rows, trees_per_row and sessions must be at least 1");
  }
  if (lidar_columns != 512 && lidar_columns != 1024 && lidar_columns != 2048) {
    return absl::InvalidArgumentError("lidar_columns must be 512, 1024 or 2048");
  }
  if (lidar_rate_hz <= 0 || camera_rate_hz <= 0 || imu_rate_hz <= 0 || gps_rate_hz <= 0) {
    return absl::InvalidArgumentError("sensor rates must be positive");
  }
  if (camera_scale <= 0.01 || camera_scale > 1.0) {
    return absl::InvalidArgumentError("camera_scale must be in (0.01, 1]");
  }
  if (walk_speed_mps <= 0 || walk_speed_var_mps >= walk_speed_mps) {
    return absl::InvalidArgumentError("walk_speed_var_mps must be below walk_speed_mps > 0");
  }
  if (lane_distance_m < canopy_radius_m + 0.3) {
    return absl::InvalidArgumentError("lane_distance_m must clear the canopy by 0.3 m");
  }
  if (std::abs(camera_stamp_offset_s) > 1.0) {
    return absl::InvalidArgumentError("camera_stamp_offset_s must be within +-1 s");
  }
  for (const double fraction :
       {cluster_fraction, interior_fraction, drop_rate, appear_rate, mask_miss_rate,
        mask_false_positive_rate, mask_merge_rate, lidar_dropout, leaf_density_first}) {
    if (fraction < 0 || fraction > 1) {
      return absl::InvalidArgumentError("fractions must be within [0, 1]");
    }
  }
  return absl::OkStatus();
}

absl::Status SetKnob(SimKnobs& knobs, const std::string& assignment) {
  const size_t eq = assignment.find('=');
  if (eq == std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat("expected key=value, got ", assignment));
  }
  std::string key = assignment.substr(0, eq);
  for (char& c : key) {
    if (c == '.' || c == '-') c = '_';
  }
  const std::string value = assignment.substr(eq + 1);
  char* end = nullptr;
  const double number = std::strtod(value.c_str(), &end);
  if (value.empty() || *end != '\0') {
    return absl::InvalidArgumentError(absl::StrCat("knob ", key, ": not a number: ", value));
  }
  for (const KnobInfo& knob : KnobTable()) {
    if (key == knob.name) {
      knobs.*knob.field = number;
      return absl::OkStatus();
    }
  }
  return absl::NotFoundError(absl::StrCat("unknown knob ", key, " (see --list-knobs)"));
}

std::string KnobListing(const SimKnobs& knobs) {
  std::string out;
  char line[256];
  for (const KnobInfo& knob : KnobTable()) {
    std::snprintf(line, sizeof(line), "%-30s %12g  %-14s %s\n", knob.name, knobs.*knob.field,
                  knob.unit, knob.description);
    out += line;
  }
  return out;
}

}  // namespace orchard::sim
