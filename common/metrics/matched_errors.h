#pragma once

// Size and position errors over the fruits matched to ground truth (fruit_matching.h).

#include <vector>

#include "metrics/estimate.h"
#include "metrics/fruit_matching.h"
#include "metrics/truth.h"

namespace orchard::metrics {

struct SizeErrors {
  std::vector<double> abs_error_cm;  // |estimated - true diameter|, one per sized matched fruit
  int matched_without_diameter = 0;  // matched estimates with no diameter (left out)
};

// Over matched estimates that have a diameter, in estimate order.
SizeErrors DiameterErrors(const TruthSession& truth, const EstimatedSession& estimate,
                          const SessionMatch& match);

// |world position - true position| in metres (after the correction of MatchSession), one per
// matched estimate, in estimate order.
std::vector<double> PositionErrors(const TruthSession& truth, const SessionMatch& match);

}  // namespace orchard::metrics
