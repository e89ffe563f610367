#pragma once

// Plain types shared by fusion, tracking, refinement, re-identification and sizing.
// Frames: `map` is the session's odometry frame (the frame of its poses and of the fruit
// positions we store); `camera` the optical frame (x right, y down, z forward); `body` the
// odometry body frame; `lidar` the sensor frame of the points.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::fusion {

// A camera image's pose, with its frame number in the session (0-based, time order).
struct CameraView {
  int64_t frame = 0;
  double stamp_s = 0.0;
  geometry::Pose map_from_camera = geometry::Pose::Identity();
};

// One fruit instance mask in one image, with the LiDAR points that support it.
struct Observation {
  int64_t frame = 0;
  double stamp_s = 0.0;
  int instance = 0;  // index in that frame's instance list
  cv::Rect box;      // mask bounding box, image pixels
  cv::Mat mask;      // CV_8UC1, box.size(), 255 inside
  int area_px = 0;
  float score = 1.0f;
  Eigen::Vector2d pixel_centroid = Eigen::Vector2d::Zero();  // mean of the mask pixels
  int points_in_mask = 0;                   // projected window points inside the mask
  std::vector<Eigen::Vector3f> points_map;  // after depth gating, map frame
  Eigen::Vector3d centroid_map = Eigen::Vector3d::Zero();  // mean of points_map
  double depth_m = 0.0;  // median camera-z depth of points_map (0 when there are none)

  bool HasPoints() const { return !points_map.empty(); }
};

}  // namespace orchard::fusion
