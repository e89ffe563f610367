#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "fusion/observation.h"
#include "geometry/camera_model.h"
#include "sizing/sizing_options.h"

namespace orchard::sizing {

struct SizeEstimate {
  std::optional<double> diameter_m;
  std::optional<double> sigma_m;
  // "sphere_fit" | "mask_extent" | "combined" | "too_sparse".
  std::string method = "too_sparse";
  int points = 0;                                    // distinct gated points over all observations
  std::optional<Eigen::Vector3d> sphere_center_map;  // when the sphere fit is valid

  // The two estimates behind the result, for reports.
  std::optional<double> sphere_diameter_m, sphere_sigma_m;
  std::optional<double> mask_diameter_m, mask_sigma_m;
  std::optional<double> sphere_rms_m;  // the valid fit's RMS radial residual
  int sphere_inliers = 0;
  int mask_observations = 0;
  bool consistent = false;  // both valid and within consistency_sigmas

  // The fruit centre: "sphere_center" (a valid, tight sphere fit), "pushed_centroid" (the
  // points' centroid moved away from the cameras along the mean viewing ray by
  // center_offset_factor * radius), "centroid" (no camera centres, or no radius) or "none".
  std::optional<Eigen::Vector3d> center_map;
  std::string center_method = "none";
};

// Diameter, its sigma and the centre of one fruit from its observations (METHOD.md B8).
// `views` give the camera centres for the centre estimate (looked up by frame; may be empty).
// Errors only for invalid options or camera.
absl::StatusOr<SizeEstimate> EstimateSize(const std::vector<fusion::Observation>& observations,
                                          const geometry::CameraModel& camera,
                                          const SizingOptions& options,
                                          const std::vector<fusion::CameraView>& views = {});

}  // namespace orchard::sizing
