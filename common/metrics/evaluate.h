#pragma once

// The paper's metrics (../shared/METHOD.md E) of an estimated 4D map against simulator ground
// truth: the core of `orchard eval`. See README.md in this folder for the whole procedure.
//
// Sessions: an estimated session is evaluated against the ground-truth session of the same date.
// Dates must be unique on each side, and every estimated session must have a ground-truth session;
// ground-truth sessions missing from the estimate are left out and named in `notes`. Consecutive
// session pairs are consecutive evaluated sessions in ground-truth order (index, then date).

#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "metrics/association_metrics.h"
#include "metrics/count_metrics.h"
#include "metrics/estimate.h"
#include "metrics/fruit_matching.h"
#include "metrics/summary_stats.h"
#include "metrics/truth.h"

namespace orchard::metrics {

struct EvalOptions {
  MatchOptions match;
  CountOptions count;

  absl::Status Validate() const;
};

struct SessionEval {
  int truth_index = 0;
  std::string date;
  std::string session;  // the estimated session's id
  int estimated = 0;
  int truth_fruits = 0;      // every true fruit of the session
  int truth_observable = 0;  // the ones counts are measured against
  SessionCounts counts;
  BatchSummary batches;
  // Matching (fruit_matching.h), without the per-fruit vectors.
  int matched = 0;
  int matched_observable = 0;
  bool alignment_refined = false;
  int alignment_rounds = 0;
  int alignment_pairs = 0;
  double alignment_rotation_deg = 0.0;
  double alignment_mean_shift_m = 0.0;
  int matched_without_refinement = 0;
  SummaryStats size_abs_error_cm;
  int matched_without_diameter = 0;
  SummaryStats position_error_m;
};

struct SessionPairEval {
  std::string from_session, to_session;  // estimated session ids
  std::string from_date, to_date;
  AssociationScore score;
};

struct EvalReport {
  EvalOptions options;
  std::vector<SessionEval> sessions;
  // Over all evaluated sessions.
  CountError count;      // summed estimated and observable counts
  BatchSummary batches;  // over the batches of every session
  SummaryStats size_abs_error_cm;
  SummaryStats position_error_m;
  std::vector<SessionPairEval> pairs;
  // Means over the pairs where the value exists.
  std::optional<double> mean_precision;
  std::optional<double> mean_recall;
  std::optional<double> mean_f1;
  std::vector<std::string> notes;  // e.g. ground-truth sessions not in the estimate
};

absl::StatusOr<EvalReport> Evaluate(const GroundTruth& truth, const EstimatedMap& estimate,
                                    const EvalOptions& options);

}  // namespace orchard::metrics
