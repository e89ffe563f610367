#include "localize/options_table.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace orchard::localize {
namespace {

using nlohmann::json;

void Flatten(const json& value, const std::string& prefix, json* out) {
  if (value.is_object()) {
    for (auto it = value.begin(); it != value.end(); ++it) {
      Flatten(it.value(), prefix.empty() ? it.key() : prefix + "." + it.key(), out);
    }
    return;
  }
  (*out)[prefix] = value;
}

absl::Status Assign(const std::string& key, const json& v, const OptionRef& ref) {
  auto wrong = [&](const char* want) {
    return absl::InvalidArgumentError(
        absl::StrCat("parameter ", key, ": expected ", want, ", got ", v.dump()));
  };
  if (auto* b = std::get_if<bool*>(&ref.field)) {
    if (!v.is_boolean()) return wrong("true or false");
    **b = v.get<bool>();
  } else if (auto* i = std::get_if<int*>(&ref.field)) {
    if (!v.is_number_integer() &&
        !(v.is_number() && std::floor(v.get<double>()) == v.get<double>())) {
      return wrong("an integer");
    }
    **i = static_cast<int>(v.get<double>());
  } else if (auto* d = std::get_if<double*>(&ref.field)) {
    if (!v.is_number()) return wrong("a number");
    **d = v.get<double>();
  } else if (auto* s = std::get_if<std::string*>(&ref.field)) {
    if (!v.is_string()) return wrong("a string");
    **s = v.get<std::string>();
  }
  return absl::OkStatus();
}

}  // namespace

std::vector<OptionRef> OptionRefs(LocalizeOptions& o) {
  return {
      {"segmentation.backend", &o.segmentation.backend},
      {"segmentation.model_path", &o.segmentation.model_path},
      {"segmentation.min_area_px", &o.segmentation.min_area_px},
      {"segmentation.builtin.work_scale", &o.segmentation.builtin.work_scale},
      {"segmentation.builtin.red_min_saturation", &o.segmentation.builtin.red_min_saturation},
      {"segmentation.builtin.green_hue_high", &o.segmentation.builtin.green_hue_high},
      {"segmentation.builtin.green_min_saturation", &o.segmentation.builtin.green_min_saturation},
      {"segmentation.builtin.min_value", &o.segmentation.builtin.min_value},
      {"segmentation.builtin.morph_size", &o.segmentation.builtin.morph_size},
      {"segmentation.builtin.min_radius_px", &o.segmentation.builtin.min_radius_px},
      {"segmentation.builtin.peak_merge_ratio", &o.segmentation.builtin.peak_merge_ratio},
      {"segmentation.builtin.min_circle_fill", &o.segmentation.builtin.min_circle_fill},
      {"segmentation.builtin.trim_radius_fraction", &o.segmentation.builtin.trim_radius_fraction},
      {"segmentation.builtin.min_shading", &o.segmentation.builtin.min_shading},
      {"segmentation.builtin.max_mean_hue_margin", &o.segmentation.builtin.max_mean_hue_margin},
      {"segmentation.builtin.round_mean_hue_margin", &o.segmentation.builtin.round_mean_hue_margin},
      {"segmentation.builtin.round_min_fill", &o.segmentation.builtin.round_min_fill},
      {"segmentation.builtin.round_min_shading", &o.segmentation.builtin.round_min_shading},
      {"segmentation.builtin.fragment_max_radius_px",
       &o.segmentation.builtin.fragment_max_radius_px},
      {"segmentation.builtin.core_retry", &o.segmentation.builtin.core_retry},
      {"segmentation.builtin.fragment_image_ratio", &o.segmentation.builtin.fragment_image_ratio},
      {"segmentation.builtin.fragment_reach", &o.segmentation.builtin.fragment_reach},
      {"segmentation.builtin.fragment_size_ratio", &o.segmentation.builtin.fragment_size_ratio},
      {"window.deskew_step_s", &o.window.deskew_step_s},
      {"odometry.source", &o.odometry_source},
      {"odometry.lidar.level_with_ground", &o.lidar_odometry.level_with_ground},
      {"odometry.lidar.scan_voxel_m", &o.lidar_odometry.registration.scan_voxel_m},
      {"odometry.lidar.map_voxel_m", &o.lidar_odometry.registration.map_voxel_m},
      {"odometry.lidar.max_registration_points",
       &o.lidar_odometry.registration.max_registration_points},
      {"odometry.lidar.max_iterations", &o.lidar_odometry.registration.max_iterations},
      {"odometry.lidar.kernel_sigma", &o.lidar_odometry.registration.kernel_sigma},
      {"odometry.lidar.prior_translation_m", &o.lidar_odometry.registration.prior_translation_m},
      {"odometry.lidar.prior_rotation_rad", &o.lidar_odometry.registration.prior_rotation_rad},
      {"odometry.lidar.trunks", &o.lidar_odometry.registration.trunks.enabled},
      {"odometry.lidar.use_gyro", &o.lidar_odometry.use_gyro},
      {"odometry.lidar.gyro_prior_rotation_rad", &o.lidar_odometry.gyro_prior_rotation_rad},
      {"pose_correction.enabled", &o.pose_correction.enabled},
      {"pose_correction.scan_voxel_m", &o.pose_correction.scan_voxel_m},
      {"pose_correction.map_voxel_m", &o.pose_correction.map_voxel_m},
      {"pose_correction.max_range_m", &o.pose_correction.max_range_m},
      {"pose_correction.max_registration_points", &o.pose_correction.max_registration_points},
      {"pose_correction.max_iterations", &o.pose_correction.max_iterations},
      {"pose_correction.prior_translation_m", &o.pose_correction.prior_translation_m},
      {"pose_correction.prior_rotation_rad", &o.pose_correction.prior_rotation_rad},
      {"pose_correction.turn_prior_rotation_rad", &o.pose_correction.turn_prior_rotation_rad},
      {"pose_correction.model", &o.pose_correction.model},
      {"pose_correction.trunks.enabled", &o.pose_correction.trunks.enabled},
      {"pose_correction.trunks.max_range_m", &o.pose_correction.trunks.max_range_m},
      {"pose_correction.trunks.min_sigma_m", &o.pose_correction.trunks.min_sigma_m},
      {"pose_correction.trunks.association_gate_m", &o.pose_correction.trunks.association_gate_m},
      {"fusion.window_s", &o.fusion.window_s},
      {"fusion.min_depth_m", &o.fusion.min_depth_m},
      {"fusion.max_depth_m", &o.fusion.max_depth_m},
      {"fusion.depth_gating", &o.fusion.depth_gating},
      {"fusion.depth_gap_m", &o.fusion.depth_gap_m},
      {"fusion.min_cluster_points", &o.fusion.min_cluster_points},
      {"fusion.max_cluster_depth_m", &o.fusion.max_cluster_depth_m},
      {"fusion.min_cluster_fraction", &o.fusion.min_cluster_fraction},
      {"fusion.occlusion_test", &o.fusion.occlusion_test},
      {"fusion.occlusion_cell_px", &o.fusion.occlusion_cell_px},
      {"fusion.occlusion_tolerance_m", &o.fusion.occlusion_tolerance_m},
      {"rig.camera_turn_x_deg", &o.rig.camera_turn_x_deg},
      {"rig.camera_turn_y_deg", &o.rig.camera_turn_y_deg},
      {"rig.camera_turn_z_deg", &o.rig.camera_turn_z_deg},
      {"rig.camera_shift_x_m", &o.rig.camera_shift_x_m},
      {"rig.camera_shift_y_m", &o.rig.camera_shift_y_m},
      {"rig.camera_shift_z_m", &o.rig.camera_shift_z_m},
      {"rig.camera_time_offset_s", &o.rig.camera_time_offset_s},
      {"extrinsic_check.enabled", &o.extrinsic_check.enabled},
      {"extrinsic_check.correct", &o.extrinsic_check.correct},
      {"extrinsic_check.early_fraction", &o.extrinsic_check.early_fraction},
      {"extrinsic_check.reuse", &o.extrinsic_check.reuse},
      {"extrinsic_check.every_n_frames", &o.extrinsic_check.every_n_frames},
      {"extrinsic_check.max_masks", &o.extrinsic_check.max_masks},
      {"extrinsic_check.max_angle_deg", &o.extrinsic_check.max_angle_deg},
      {"extrinsic_check.initial_step_deg", &o.extrinsic_check.initial_step_deg},
      {"extrinsic_check.final_step_deg", &o.extrinsic_check.final_step_deg},
      {"extrinsic_check.max_shift_m", &o.extrinsic_check.max_shift_m},
      {"extrinsic_check.shift_step_m_per_deg", &o.extrinsic_check.shift_step_m_per_deg},
      {"extrinsic_check.warn_shift_m", &o.extrinsic_check.warn_shift_m},
      {"extrinsic_check.max_time_offset_s", &o.extrinsic_check.max_time_offset_s},
      {"extrinsic_check.time_step_s_per_deg", &o.extrinsic_check.time_step_s_per_deg},
      {"extrinsic_check.warn_time_offset_s", &o.extrinsic_check.warn_time_offset_s},
      {"extrinsic_check.ridge_moves", &o.extrinsic_check.ridge_moves},
      {"extrinsic_check.ring_px", &o.extrinsic_check.ring_px},
      {"extrinsic_check.min_mask_px", &o.extrinsic_check.min_mask_px},
      {"extrinsic_check.min_area_quantile", &o.extrinsic_check.min_area_quantile},
      {"extrinsic_check.min_points", &o.extrinsic_check.min_points},
      {"extrinsic_check.max_points_per_mask", &o.extrinsic_check.max_points_per_mask},
      {"extrinsic_check.depth_margin_m", &o.extrinsic_check.depth_margin_m},
      {"extrinsic_check.profile_step_deg", &o.extrinsic_check.profile_step_deg},
      {"extrinsic_check.warn_angle_deg", &o.extrinsic_check.warn_angle_deg},
      {"extrinsic_check.min_z", &o.extrinsic_check.min_z},
      {"extrinsic_check.min_masks", &o.extrinsic_check.min_masks},
      {"extrinsic_check.block_frames", &o.extrinsic_check.block_frames},
      {"tracking.min_iou", &o.tracking.min_iou},
      {"tracking.max_missed_frames", &o.tracking.max_missed_frames},
      {"tracking.fallback_to_mask_iou", &o.tracking.fallback_to_mask_iou},
      {"tracking.reference_observations", &o.tracking.reference_observations},
      {"tracking.min_footprint_coverage", &o.tracking.min_footprint_coverage},
      {"tracking.max_centroid_distance_m", &o.tracking.max_centroid_distance_m},
      {"tracking.max_lateral_m", &o.tracking.max_lateral_m},
      {"sphere_merge.max_distance_fraction", &o.sphere_merge.max_distance_fraction},
      {"sphere_merge.max_shared_distance_fraction", &o.sphere_merge.max_shared_distance_fraction},
      {"sphere_merge.max_shared_span_fraction", &o.sphere_merge.max_shared_span_fraction},
      {"sphere_merge.diameter_floor", &o.sphere_merge.diameter_floor},
      {"sphere_merge.one_sphere_reach_fraction", &o.sphere_merge.one_sphere_reach_fraction},
      {"sphere_merge.one_sphere_max_diameter_ratio", &o.sphere_merge.one_sphere_max_diameter_ratio},
      {"sphere_merge.one_sphere_min_inlier_fraction",
       &o.sphere_merge.one_sphere_min_inlier_fraction},
      {"sphere_merge.one_sphere_max_rms_ratio", &o.sphere_merge.one_sphere_max_rms_ratio},
      {"fragment_merge.max_distance_m", &o.fragment_merge.max_distance_m},
      {"fragment_merge.nearest_in_time", &o.fragment_merge.nearest_in_time},
      {"fragment_merge.max_lateral_m", &o.fragment_merge.max_lateral_m},
      {"fragment_merge.max_mask_px", &o.fragment_merge.max_mask_px},
      {"fragment_merge.max_session_mask_px", &o.fragment_merge.max_session_mask_px},
      {"fragment_merge.fast_camera_max_session_mask_px",
       &o.fragment_merge.fast_camera_max_session_mask_px},
      {"count.min_consecutive_frames", &o.count.min_consecutive_frames},
      {"count.min_total_frames", &o.count.min_total_frames},
      {"count.max_gap_frames", &o.count.max_gap_frames},
      {"count.filled_gap_frames", &o.count.filled_gap_frames},
      {"count.isolated_min_total_frames", &o.count.isolated_min_total_frames},
      {"count.isolated_min_distance_m", &o.count.isolated_min_distance_m},
      {"count.reference_rate_hz", &o.count.reference_rate_hz},
      {"count.reference_speed_mps", &o.count.reference_speed_mps},
      {"refinement.enabled", &o.refinement.enabled},
      {"refinement.position_bound_m", &o.refinement.position_bound_m},
      {"refinement.loss", &o.refinement.loss},
      {"refinement.loss_scale_px", &o.refinement.loss_scale_px},
      {"refinement.refine_poses", &o.refinement.refine_poses},
      {"refinement.pose_prior_rotation_sigma_rad", &o.refinement.pose_prior_rotation_sigma_rad},
      {"refinement.pose_prior_translation_sigma_m", &o.refinement.pose_prior_translation_sigma_m},
      {"refinement.min_observations_per_fruit", &o.refinement.min_observations_per_fruit},
      {"refinement.max_iterations", &o.refinement.max_iterations},
      {"reid.enabled", &o.reid.enabled},
      {"reid.max_distance_m", &o.reid.max_distance_m},
      {"reid.min_iou", &o.reid.min_iou},
      {"reid.views_per_side", &o.reid.views_per_side},
      {"reid.prune_by_bounds", &o.reid.prune_by_bounds},
      {"reid.max_lateral_m", &o.reid.max_lateral_m},
      {"reid.lateral_max_observations", &o.reid.lateral_max_observations},
      {"sizing.min_diameter_m", &o.sizing.min_diameter_m},
      {"sizing.max_diameter_m", &o.sizing.max_diameter_m},
      {"sizing.min_points_sphere", &o.sizing.min_points_sphere},
      {"sizing.ransac_threshold_m", &o.sizing.ransac_threshold_m},
      {"sizing.sphere_algebraic_start", &o.sizing.sphere_algebraic_start},
      {"sizing.max_sphere_sigma_m", &o.sizing.max_sphere_sigma_m},
      {"sizing.mask_percentile", &o.sizing.mask_percentile},
      {"sizing.mask_boundary_noise_px", &o.sizing.mask_boundary_noise_px},
      {"sizing.mask_min_area_px", &o.sizing.mask_min_area_px},
      {"sizing.consistency_sigmas", &o.sizing.consistency_sigmas},
      {"sizing.center_offset_factor", &o.sizing.center_offset_factor},
      {"sizing.max_center_sigma_m", &o.sizing.max_center_sigma_m},
      {"trees.max_distance_m", &o.trees.assign.max_distance_m},
      {"trees.slice_min_m", &o.trees.trunks.slice_min_m},
      {"trees.slice_max_m", &o.trees.trunks.slice_max_m},
      {"trees.classify_posts", &o.trees.trunks.classify_posts},
      {"trees.row_gap_m", &o.trees.layout.row_gap_m},
      {"trees.align_gate_m", &o.trees.align.gate_m},
      {"trees.max_shift_trees", &o.trees.max_shift_trees},
      {"trees.gps_search_m", &o.trees.gps_search_m},
      {"georeference.min_fixes", &o.georeference.min_fixes},
      {"georeference.min_extent_m", &o.georeference.min_extent_m},
      {"georeference.outlier_sigmas", &o.georeference.outlier_sigmas},
      {"pipeline.threads", &o.pipeline.threads},
      {"pipeline.bag_readers", &o.pipeline.bag_readers},
      {"pipeline.max_point_range_m", &o.pipeline.max_point_range_m},
      {"pipeline.max_turn_rate_dps", &o.pipeline.max_turn_rate_dps},
      {"pipeline.map_voxel_m", &o.pipeline.map_voxel_m},
      {"pipeline.map_max_range_m", &o.pipeline.map_max_range_m},
      {"pipeline.map_every_n_scans", &o.pipeline.map_every_n_scans},
      {"pipeline.count_after_reid", &o.pipeline.count_after_reid},
      {"pipeline.position", &o.pipeline.position},
      {"pipeline.min_visible_fraction", &o.pipeline.min_visible_fraction},
      {"pipeline.min_visible_frames", &o.pipeline.min_visible_frames},
      {"pipeline.visible_filled_gap_frames", &o.pipeline.visible_filled_gap_frames},
      {"pipeline.visible_diameter_floor", &o.pipeline.visible_diameter_floor},
      {"pipeline.visible_disc_in_image", &o.pipeline.visible_disc_in_image},
      {"small_fruit.max_session_diameter_m", &o.small_fruit.max_session_diameter_m},
      {"small_fruit.min_total_frames", &o.small_fruit.min_total_frames},
      {"small_fruit.min_visible_frames", &o.small_fruit.min_visible_frames},
      {"small_fruit.filled_gap_frames", &o.small_fruit.filled_gap_frames},
      {"missed_frames.fill_from_miss_rate", &o.missed_frames.fill_from_miss_rate},
      {"missed_frames.more_visible_below_miss_rate", &o.missed_frames.more_visible_below_miss_rate},
      {"missed_frames.min_observations", &o.missed_frames.min_observations},
      {"missed_frames.filled_gap_frames", &o.missed_frames.filled_gap_frames},
      {"missed_frames.min_steps", &o.missed_frames.min_steps},
  };
}

json OptionsToJson(const LocalizeOptions& options) {
  LocalizeOptions copy = options;
  json out = json::object();
  for (const OptionRef& ref : OptionRefs(copy)) {
    std::visit([&](auto* p) { out[ref.key] = *p; }, ref.field);
  }
  return out;
}

absl::Status ApplyOptionsJson(const json& values, LocalizeOptions* options) {
  if (values.is_null()) return options->Validate();
  if (!values.is_object()) {
    return absl::InvalidArgumentError("job parameters must be a JSON object");
  }
  json flat = json::object();
  Flatten(values, "", &flat);
  std::vector<OptionRef> refs = OptionRefs(*options);
  for (auto it = flat.begin(); it != flat.end(); ++it) {
    const OptionRef* ref = nullptr;
    for (const OptionRef& r : refs) {
      if (r.key == it.key()) ref = &r;
    }
    if (ref == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("unknown parameter ", it.key()));
    }
    if (absl::Status s = Assign(it.key(), it.value(), *ref); !s.ok()) return s;
  }
  return options->Validate();
}

}  // namespace orchard::localize
