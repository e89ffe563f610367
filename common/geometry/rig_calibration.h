#pragma once

#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::geometry {

// LiDAR-camera rig as in ../shared/data/orchard-rig/rig.yaml. Frames: `body` is the odometry
// body frame (Faster-LIO's), `camera` the optical frame (x right, y down, z forward),
// `lidar` the Ouster os_sensor frame. Extrinsics are static-TF style: body_from_camera maps
// camera coordinates to body coordinates (parent body, child camera).
struct RigCalibration {
  CameraModel camera;  // as the published images are (after any rotation the file mentions)
  Pose body_from_camera = Pose::Identity();
  Pose body_from_lidar = Pose::Identity();
  double camera_time_offset_s = 0.0;  // image stamp minus true exposure time
  std::string points_topic = "/ouster/points";
  std::string imu_topic = "/ouster/imu";
  std::string image_topic = "/spinnaker/image_raw";
  std::string camera_info_topic = "/spinnaker/camera_info";
  std::string odometry_topic = "/Odometry";

  absl::Status Validate() const;
};

// Reads rig.yaml or a calibration.yaml written by WriteRigCalibration. `date` (YYYY-MM-DD)
// picks `camera.intrinsics_by_session` / `camera.distortion_<date>` when the file has them.
// When `camera.rotated_90deg_before_use` is true, `resolution_wh` is the rotated size and
// the raw image (which the intrinsics describe) is [height, width] of it.
absl::StatusOr<RigCalibration> LoadRigCalibration(const std::string& path,
                                                  const std::string& date = "");
absl::StatusOr<RigCalibration> ParseRigCalibration(const std::string& yaml_text,
                                                   const std::string& date = "");

std::string RigCalibrationToYaml(const RigCalibration& rig);
absl::Status WriteRigCalibration(const std::string& path, const RigCalibration& rig);

}  // namespace orchard::geometry
