#pragma once
// Where a session's map frame lies on the earth: a fit of the map positions of the body at
// GPS fix times to the fixes' east-north-up positions.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "geometry/geodetic.h"

namespace orchard::geometry {

struct GeoFixPair {
  Eigen::Vector3d map_position = Eigen::Vector3d::Zero();  // the GPS antenna in the map frame
  Geodetic fix;
};

struct GeoreferenceOptions {
  int min_fixes = 10;
  // The fixes must spread at least this far (the longer side of their extent) for the yaw to
  // be fixed: at 0.5 m GPS noise, 5 m gives a yaw error of 1-3 degrees (the trunk alignment
  // takes the rest).
  double min_extent_m = 5.0;
  // Fixes whose residual exceeds this many robust sigmas (1.4826 x median absolute residual,
  // at least min_sigma_m) are outliers (multipath, jumps).
  double outlier_sigmas = 3.0;
  double min_sigma_m = 0.05;
  int max_iterations = 10;

  absl::Status Validate() const;
};

struct Georeference {
  LocalTangentPlane plane{Geodetic{}};  // ENU about the first fix
  // enu_from_map: a yaw about the vertical and a translation (both frames are gravity aligned).
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();
  double yaw_rad = 0.0;
  int fixes = 0;
  int inliers = 0;
  double rms_m = 0.0;     // horizontal residual over the inliers
  double extent_m = 0.0;  // the longer side of the fixes' extent in the map
  int iterations = 0;
  bool converged = false;  // the inlier set stopped changing

  // The map position of a geodetic point.
  Eigen::Vector3d ToMap(const Geodetic& g) const;
  Geodetic ToGeodetic(const Eigen::Vector3d& map) const;
  std::string BriefReport() const;

  // A stored one: ENU about `origin`, enu_from_map = a yaw about the vertical, then `shift`.
  static Georeference FromYawShift(const Geodetic& origin, double yaw_rad,
                                   const Eigen::Vector3d& shift);
};

// Errors: invalid options (InvalidArgument); too few fixes or too short a track
// (FailedPrecondition, naming the numbers).
absl::StatusOr<Georeference> FitGeoreference(const std::vector<GeoFixPair>& pairs,
                                             const GeoreferenceOptions& options = {});

}  // namespace orchard::geometry
