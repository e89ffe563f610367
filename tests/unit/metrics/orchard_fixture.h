#pragma once

// Hand-made orchards for the metrics tests: trees T1..Tn one metre apart along x, fruits on a
// jittered 0.3 m lattice around each trunk (never closer than 0.25 m to each other), sessions
// recorded in odometry frames far from the world frame.

#include <Eigen/Geometry>
#include <cmath>
#include <string>
#include <vector>

#include "metrics/estimate.h"
#include "metrics/truth.h"

namespace orchard::metrics::testing {

inline std::string FruitId(int tree, int k) {
  return "F" + std::to_string(tree) + "_" + std::to_string(k);
}

inline Eigen::Isometry3d WorldFromOdom(int session) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.rotate(Eigen::AngleAxisd(0.3 * (session + 1), Eigen::Vector3d::UnitZ()));
  t.pretranslate(Eigen::Vector3d(5.0, -3.0, 0.2) * (session + 1));
  return t;
}

// Every fruit observable, in every session, diameter 5 cm + 1 mm per session.
inline GroundTruth MakeOrchard(int trees, int fruits_per_tree, int sessions) {
  GroundTruth truth;
  for (int t = 1; t <= trees; ++t) {
    truth.trees.push_back({"T" + std::to_string(t), "R1", Eigen::Vector3d(t - 1.0, 0.0, 0.0)});
  }
  const char* dates[] = {"2024-06-12", "2024-07-04", "2024-07-19", "2024-08-13"};
  for (int s = 0; s < sessions; ++s) {
    TruthSession session;
    session.index = s;
    session.date = dates[s];
    session.world_from_odom = WorldFromOdom(s);
    for (int t = 1; t <= trees; ++t) {
      for (int k = 0; k < fruits_per_tree; ++k) {
        const double jitter = 0.02 * std::sin(7.0 * t + 3.0 * k);
        const Eigen::Vector3d p(t - 1.0 - 0.3 + 0.3 * (k % 3) + jitter, 0.5 + jitter,
                                1.0 + 0.3 * (k / 3) - jitter);
        session.fruits.push_back({FruitId(t, k), "T" + std::to_string(t), p, 0.05 + 0.001 * s,
                                  /*observable=*/true});
      }
    }
    truth.sessions.push_back(std::move(session));
  }
  return truth;
}

// What a perfect service exports: every observable fruit, in the odometry frame, with its true
// diameter and tree, and one identity per true fruit across sessions.
inline EstimatedMap PerfectEstimate(const GroundTruth& truth) {
  EstimatedMap map;
  for (const TruthSession& ts : truth.sessions) {
    EstimatedSession es;
    es.id = "S" + std::to_string(ts.index + 1);
    es.date = ts.date;
    const Eigen::Isometry3d odom_from_world = ts.world_from_odom.inverse();
    for (const TruthFruit& f : ts.fruits) {
      if (!f.observable) continue;
      es.fruits.push_back({"E" + std::to_string(ts.index) + "_" + f.id,
                           odom_from_world * f.position, f.diameter_m, f.tree, "I_" + f.id});
    }
    map.sessions.push_back(std::move(es));
  }
  return map;
}

}  // namespace orchard::metrics::testing
