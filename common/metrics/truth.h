#pragma once

// Ground truth as the simulator writes it (ground_truth.json of ../shared/INTERFACES.md), as
// plain values. Positions are in the world frame, metres.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace orchard::metrics {

struct TruthTree {
  std::string id;
  std::string row;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // trunk base, world frame
};

struct TruthFruit {
  std::string id;  // the same physical fruit has the same id in every session
  std::string tree;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world frame
  double diameter_m = 0.0;
  bool observable = false;  // counted by a human annotator: counts are measured against these
};

struct TruthSession {
  int index = 0;
  std::string date;  // YYYY-MM-DD
  // Maps the session's odometry frame (the frame of the exported fruit positions) to world.
  Eigen::Isometry3d world_from_odom = Eigen::Isometry3d::Identity();
  std::vector<TruthFruit> fruits;  // every fruit that exists in the session
};

struct GroundTruth {
  std::vector<TruthTree> trees;
  std::vector<TruthSession> sessions;
};

}  // namespace orchard::metrics
