#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "knobs.h"
#include "orchard_model.h"
#include "scene.h"

namespace orchard::sim {

struct FruitState {
  bool present = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world frame
  double diameter_m = 0.0;
  double red = 0.0;  // 0 green .. 1 fully red
};

struct SessionWorld {
  int index = 0;
  std::string date;
  int day_of_year = 0;
  double leaf_density = 1.0;
  std::vector<FruitState> fruits;  // parallel to OrchardModel::fruits
  Scene scene;
};

double FruitDiameter(const SimKnobs& knobs, const FruitSpec& fruit, double day_of_year);
double FruitRedness(const SimKnobs& knobs, const FruitSpec& fruit, double day_of_year);
double LeafDensity(const SimKnobs& knobs, int session);

SessionWorld BuildSessionWorld(const OrchardModel& model, const SimKnobs& knobs, int session,
                               uint64_t seed);

}  // namespace orchard::sim
