#pragma once

#include "geometry/rig_calibration.h"

namespace orchard::sim {

// The real rig of shared/data/orchard-rig/rig.yaml (2024-07-19 intrinsics and distortion,
// raw 2448x2048 image, body -> camera extrinsic); body_from_lidar is identity (the Faster-LIO
// body frame is os_sensor here).
geometry::RigCalibration DefaultRig();

}  // namespace orchard::sim
