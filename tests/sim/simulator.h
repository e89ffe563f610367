#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "knobs.h"

namespace orchard::sim {

struct SimOptions {
  std::string scenario = "tiny";
  uint64_t seed = 1;
  std::string out_dir;
  SimKnobs knobs;
  bool progress = true;
  std::string frames_dir;  // when set, a few rendered frames are saved as PNG
  int frames_session = 0;  // of this session

  absl::Status Validate() const;
};

struct SimSummary {
  std::vector<std::string> bags;
  std::vector<uint64_t> bag_bytes;
  int fruits_total = 0;
  int fruits_observable = 0;  // over all sessions
  int scans = 0;
  int images = 0;
  double seconds = 0.0;
};

// Writes the scenario's session bags, ground_truth.json, trees.csv and calibration.yaml.
absl::StatusOr<SimSummary> RunSimulation(const SimOptions& options);

}  // namespace orchard::sim
