#pragma once

// The simulator's true trees in one session's odometry frame, for the benchmark tools that
// score detections against ground_truth.json (read with orchard eval's reader).

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "metrics/truth.h"

namespace orchard::bench {

// Trees of `truth_path` with positions mapped by the inverse of session `session`'s
// world_from_odom. Errors name the file (the reader's) or the missing session.
absl::StatusOr<std::vector<metrics::TruthTree>> TruthTreesInOdom(const std::string& truth_path,
                                                                 int session);

}  // namespace orchard::bench
