// Copyright 2024 Orchard4D authors.
//
// Sensor profile overrides from a calibration file (`--calibration FILE`):
// JSON (.json, or text starting with '{') or the YAML subset of
// simple_yaml.h (rig.yaml, the simulator's calibration.yaml). Only what the file names changes; the
// rest is `base`.
//
// Topic keys, for each profile field F ("points_topic") and its short name S
// ("points"): F, topics.F, topics.S, sensor_profile.F, sensor_profile.S, and
// the rig.yaml / simulator calibration.yaml spellings lidar.points_topic,
// lidar.imu_topic, lidar.lidar_packets_topic, lidar.metadata_topic,
// camera.topic, camera.image_topic, camera.info_topic,
// camera.camera_info_topic, odometry.topic,
// odometry_outputs_used_by_dataset_tools.odometry_topic, gps.topic,
// masks.topic. An empty value (or null, ~) disables an optional input.
// Also: discover_topics_by_type (true/false); any key ending in
// registered_cloud_topic adds an excluded topic; any key containing
// "intrinsic" or "camera_matrix" marks camera intrinsics as provided, and any
// containing "extrinsic" the LiDAR-camera extrinsic.

#ifndef ORCHARD_SERVER_BAG_SENSOR_PROFILE_FILE_H_
#define ORCHARD_SERVER_BAG_SENSOR_PROFILE_FILE_H_

#include <string>

#include "absl/status/statusor.h"
#include "server/bag/sensor_profile.h"
#include "server/bag/simple_yaml.h"

namespace orchard::bag {

// Errors name the file: NotFound, InvalidArgument("FILE: line 3: ...") for a
// syntax error, InvalidArgument("FILE: ...") for conflicting keys or an
// invalid resulting profile.
absl::StatusOr<SensorProfile> LoadSensorProfile(
    const std::string& path, const SensorProfile& base = SensorProfile::OrchardRig());

// The same from already parsed key/value pairs; `source` names them in errors.
absl::StatusOr<SensorProfile> ApplySensorProfileOverrides(const FlatConfig& config,
                                                          const std::string& source,
                                                          const SensorProfile& base);

// Flattens a JSON document to dotted keys: scalars as text, null as "",
// arrays as JSON text.
absl::StatusOr<FlatConfig> ParseFlatJson(const std::string& text);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_SENSOR_PROFILE_FILE_H_
