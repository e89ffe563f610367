#pragma once

#include <string>
#include <vector>

#include "absl/status/status.h"

namespace orchard::sim {

// Every realism parameter of the simulator. Booleans are 0/1. Units are in the names and in
// KnobTable(); the defaults here are those of scenario `row`.
struct SimKnobs {
  // World layout.
  double rows = 1;
  double trees_per_row = 10;
  double sessions = 4;
  double tree_spacing_m = 1.0;
  double row_spacing_m = 3.5;
  double canopy_radius_m = 0.55;
  double canopy_top_m = 3.2;
  double canopy_base_m = 0.5;
  double leaves_per_tree = 3400;
  double leaf_radius_m = 0.042;
  double leaf_density_first = 0.65;
  double post_every_trees = 5;
  double wires = 1;
  // Fruits.
  double fruits_per_tree_mean = 30;
  double fruits_per_tree_sigma = 10;
  double cluster_fraction = 0.3;
  double interior_fraction = 0.12;
  double fruit_height_min_m = 0.5;
  double fruit_height_max_m = 3.0;
  double growth_start_diameter_m = 0.005;
  double growth_final_diameter_m = 0.075;
  double growth_final_sigma_m = 0.006;
  double growth_midpoint_doy = 182;
  double growth_midpoint_sigma_days = 5;
  double growth_tau_days = 20;
  double color_change_doy = 205;
  double color_change_sigma_days = 10;
  double color_change_tau_days = 6;
  double sag_max_m = 0.05;
  double jitter_m = 0.015;
  double drop_rate = 0.10;
  double drop_early_factor = 1.5;
  double appear_rate = 0.02;
  // Trajectory.
  double walk_speed_mps = 0.75;
  double walk_speed_var_mps = 0.15;
  double lane_distance_m = 1.75;
  double lane_distance_var_m = 0.2;
  double sensor_height_m = 1.5;
  double sway_m = 0.02;
  double sway_deg = 2.0;
  double start_offset_m = 2.0;
  double heading_offset_deg = 6.0;
  double row_end_margin_m = 1.5;
  // LiDAR.
  double lidar_columns = 1024;
  double lidar_rate_hz = 10;
  double lidar_range_noise_m = 0.01;
  double lidar_dropout = 0.01;
  double lidar_min_range_m = 0.3;
  double lidar_max_range_m = 50;
  double lidar_packets = 0;  // 1: raw Ouster packets instead of point clouds
  // IMU.
  double imu_rate_hz = 100;
  double imu_gyro_noise_rps = 0.003;
  double imu_accel_noise_mps2 = 0.03;
  double imu_gyro_bias_rps = 0.002;
  double imu_accel_bias_mps2 = 0.05;
  // Camera.
  double camera_scale = 0.4;
  double camera_rate_hz = 5;
  double camera_bayer = 0;
  double camera_noise_dn = 2.0;
  double camera_exposure_ms = 5.0;
  double camera_motion_blur = 1;
  double light_brightness_var = 0.15;
  double light_white_balance_var = 0.05;
  double light_shadow_strength = 0.6;
  // Detections on /fruit_masks.
  double masks = 1;
  double mask_miss_rate = 0.10;
  double mask_false_positive_rate = 0.03;
  double mask_merge_rate = 0.05;
  double mask_leakage_px = 1.0;
  double mask_noise_px = 1.0;
  double mask_min_area_px = 12;
  // Odometry, GPS, calibration.
  double odometry = 1;
  double odom_drift_percent = 0.5;
  double odom_yaw_drift_deg_per_100m = 1.0;
  double gps_rate_hz = 5;
  double gps_noise_m = 0.5;
  double gps_origin_lat_deg = 40.1570;
  double gps_origin_lon_deg = -76.3070;
  double gps_origin_alt_m = 110.0;
  double calib_rotation_error_deg = 0.0;
  double calib_translation_error_m = 0.0;
  double camera_stamp_offset_s = 0.0;  // image stamp minus true exposure; calibration says 0
  // Ground truth.
  double gt_visible_fraction_min = 0.3;
  double gt_min_visible_px = 6;
  double gt_min_frames = 4;

  absl::Status Validate() const;
};

struct KnobInfo {
  const char* name;
  const char* unit;
  const char* description;
  double SimKnobs::*field;
};

const std::vector<KnobInfo>& KnobTable();
absl::Status SetKnob(SimKnobs& knobs, const std::string& assignment);  // "name=value"
std::string KnobListing(const SimKnobs& knobs);

}  // namespace orchard::sim
