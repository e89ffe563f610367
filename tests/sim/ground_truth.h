#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/pose.h"
#include "knobs.h"
#include "orchard_model.h"

namespace orchard::sim {

struct FruitTruth {
  int fruit = 0;                                       // index into OrchardModel::fruits
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world frame
  double diameter_m = 0.0;
  double red = 0.0;
  int frames_visible = 0;
  // Frames that count and whose visible part is large enough for the simulated detector to
  // report (mask_min_area_px): without misses, what a mask-based count can see at best.
  int frames_detectable = 0;
  double best_visible_fraction = 0.0;
  bool observable = false;
};

struct SessionTruth {
  int index = 0;
  std::string date;
  std::vector<std::string> bags;
  geometry::Pose world_from_odom = geometry::Pose::Identity();
  double duration_s = 0.0;
  double distance_m = 0.0;
  std::vector<FruitTruth> fruits;  // the fruits that exist in this session
};

// ground_truth.json as ../shared/INTERFACES.md fixes it, with fixed float precision so the
// same inputs give the same bytes.
std::string GroundTruthJson(const std::string& scenario, uint64_t seed, const SimKnobs& knobs,
                            const OrchardModel& model, const std::vector<SessionTruth>& sessions);

// trees.csv for `orchard trees import`: tree_id,row,x,y,z in the first session's odometry frame.
std::string TreesCsv(const OrchardModel& model, const geometry::Pose& world_from_odom0);
// The same trees as `tree_id,row,lat,lon` (WGS84 degrees, the GPS model's georeference).
std::string TreesLatLonCsv(const OrchardModel& model, const SimKnobs& knobs);

}  // namespace orchard::sim
