#include "metrics/matched_errors.h"

#include <cmath>

namespace orchard::metrics {

SizeErrors DiameterErrors(const TruthSession& truth, const EstimatedSession& estimate,
                          const SessionMatch& match) {
  SizeErrors errors;
  for (size_t i = 0; i < match.truth_of_estimate.size() && i < estimate.fruits.size(); ++i) {
    const int j = match.truth_of_estimate[i];
    if (j < 0) continue;
    const std::optional<double>& d = estimate.fruits[i].diameter_m;
    if (!d.has_value()) {
      ++errors.matched_without_diameter;
      continue;
    }
    errors.abs_error_cm.push_back(100.0 * std::abs(*d - truth.fruits[j].diameter_m));
  }
  return errors;
}

std::vector<double> PositionErrors(const TruthSession& truth, const SessionMatch& match) {
  std::vector<double> errors;
  for (size_t i = 0; i < match.truth_of_estimate.size() && i < match.world_positions.size(); ++i) {
    const int j = match.truth_of_estimate[i];
    if (j >= 0) errors.push_back((match.world_positions[i] - truth.fruits[j].position).norm());
  }
  return errors;
}

}  // namespace orchard::metrics
