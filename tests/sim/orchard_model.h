#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "knobs.h"

namespace orchard::sim {

enum class Material : uint8_t { kNone, kGround, kWood, kPost, kWire, kLeaf, kFruit };

struct TreeSpec {
  std::string id;                                  // T01, T02, ... over all rows
  std::string row;                                 // R1, R2, ...
  Eigen::Vector3d base = Eigen::Vector3d::Zero();  // trunk at the ground, world frame
  double canopy_radius_m = 0.5;                    // along the row; 0.75 of it across
};

struct CylinderSpec {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  double radius_m = 0.01;
  Material material = Material::kWood;
};

struct LeafSpec {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double radius_m = 0.04;
  double density_rank = 0.0;  // present in a session when below that session's leaf density
  Eigen::Vector3f color = Eigen::Vector3f::Zero();  // linear RGB in [0, 1]
};

// One physical fruit over the whole season.
struct FruitSpec {
  std::string id;  // F00001, ...
  int tree = 0;
  int cluster = -1;  // fruits of one touching cluster share it
  bool interior = false;
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // centre before sag and jitter
  double final_diameter_m = 0.075;
  double growth_midpoint_doy = 182;
  double color_change_doy = 205;
  double red_max = 1.0;
  double hue_shift = 0.0;
  Eigen::Vector3d blush_direction = Eigen::Vector3d::UnitX();
  double sag_max_m = 0.0;
  int born_session = 0;        // first session it exists in
  int gone_session = 1 << 30;  // first session it no longer exists in (dropped)
  uint64_t motion_key = 0;     // shared by a cluster: it moves as one
};

struct OrchardModel {
  std::vector<TreeSpec> trees;
  std::vector<CylinderSpec> cylinders;
  std::vector<LeafSpec> leaves;
  std::vector<FruitSpec> fruits;
  std::vector<std::string> dates;
  Eigen::Vector3d bounds_min = Eigen::Vector3d::Zero();
  Eigen::Vector3d bounds_max = Eigen::Vector3d::Zero();
};

OrchardModel GenerateOrchard(const SimKnobs& knobs, uint64_t seed);

// Canopy radius fraction at a height (spindle: wide low, narrow at the top); 0 outside.
double CanopyProfile(const SimKnobs& knobs, double z);

}  // namespace orchard::sim
