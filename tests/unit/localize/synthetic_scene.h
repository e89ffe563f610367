#pragma once

// A small synthetic session for pipeline tests: spheres (fruits) in front of a camera that
// moves sideways, LiDAR scans sampled on their visible surfaces and on a wall behind them,
// and label images rendered by ray casting (the masks backend's input).

#include <Eigen/Core>
#include <vector>

#include "fusion/sensor_data.h"
#include "geometry/camera_model.h"
#include "localize/localizer.h"

namespace orchard::testing {

struct SceneFruit {
  Eigen::Vector3d center;
  double radius;
};

struct SyntheticScene {
  geometry::CameraModel camera;
  localize::RigState rig;
  std::vector<SceneFruit> fruits;
  std::vector<fusion::PoseSample> poses;  // 10 Hz
  std::vector<fusion::LidarScan> scans;   // 10 Hz, stamps = scan start
  std::vector<fusion::CameraFrame> frames;
};

struct SceneOptions {
  int fruits = 12;
  double duration_s = 5.0;
  double speed_mps = 0.5;
  double camera_rate_hz = 5.0;
  double range_noise_m = 0.003;
  double mask_miss_rate = 0.0;  // each fruit's mask is left out of a frame with this probability
  unsigned seed = 7;
};

SyntheticScene MakeScene(const SceneOptions& options = {});

// Feeds the scene in time order, as the bag source would.
absl::Status Feed(const SyntheticScene& scene, localize::SessionLocalizer* localizer);

}  // namespace orchard::testing
