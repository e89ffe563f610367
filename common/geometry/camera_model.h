#pragma once

#include <Eigen/Core>
#include <optional>

#include "absl/status/status.h"

namespace orchard::geometry {

// Pinhole camera with radial-tangential (plumb_bob) distortion, as Kalibr's pinhole-radtan
// and ROS CameraInfo with D = [k1, k2, p1, p2, 0]. Camera frame: x right, y down, z forward.
struct CameraModel {
  int width = 0;
  int height = 0;
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  double k1 = 0.0;
  double k2 = 0.0;
  double p1 = 0.0;
  double p2 = 0.0;

  absl::Status Validate() const;
};

// The same camera with the image resized by `factor` (pixel centres kept aligned).
CameraModel ScaledCamera(const CameraModel& camera, double factor);

// Normalised image coordinates (x/z, y/z) -> distorted normalised coordinates.
Eigen::Vector2d Distort(const CameraModel& camera, const Eigen::Vector2d& normalized);
// Inverse of Distort by fixed-point iteration.
Eigen::Vector2d Undistort(const CameraModel& camera, const Eigen::Vector2d& distorted);

// Pixel of a point in the camera frame; nullopt behind the camera (z <= min_depth).
std::optional<Eigen::Vector2d> Project(const CameraModel& camera, const Eigen::Vector3d& point,
                                       double min_depth = 1e-6);
// Unit ray in the camera frame through a pixel.
Eigen::Vector3d Unproject(const CameraModel& camera, const Eigen::Vector2d& pixel);
bool InImage(const CameraModel& camera, const Eigen::Vector2d& pixel);

}  // namespace orchard::geometry
