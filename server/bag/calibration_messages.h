// Copyright 2024 Orchard4D authors.
//
// Calibration messages: sensor_msgs/CameraInfo -> geometry::CameraModel and
// tf2_msgs/TFMessage (/tf_static) -> static transforms.

#ifndef ORCHARD_SERVER_BAG_CALIBRATION_MESSAGES_H_
#define ORCHARD_SERVER_BAG_CALIBRATION_MESSAGES_H_

#include <sensor_msgs/CameraInfo.h>
#include <tf2_msgs/TFMessage.h>

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::bag {

// Pinhole intrinsics from K; distortion "plumb_bob" (or "rational_polynomial"
// whose extra terms are all zero) with D = [k1, k2, p1, p2(, k3)]; an empty
// model or D means no distortion. InvalidArgument (naming the model and
// coefficients) for a nonzero k3, other distortion models (equidistant...),
// an unset K (all zero) or binning/ROI: the CameraModel cannot represent
// them, so the images would be projected wrongly. A calibration profile with
// intrinsics is the way out (frame_source then only warns).
absl::StatusOr<geometry::CameraModel> CameraModelFromInfo(const sensor_msgs::CameraInfo& info);

struct StaticTransform {
  std::string parent;  // header.frame_id, without a leading '/'
  std::string child;   // child_frame_id, likewise
  geometry::Pose parent_from_child = geometry::Pose::Identity();
};

// InvalidArgument for an empty frame name or a non-finite / zero quaternion.
absl::StatusOr<std::vector<StaticTransform>> StaticTransformsFromTf(
    const tf2_msgs::TFMessage& message);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_CALIBRATION_MESSAGES_H_
