#pragma once

// Count metrics of the paper (../shared/METHOD.md E): estimated against ground-truth observable
// fruits, in total and per tree batch.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "metrics/estimate.h"
#include "metrics/summary_stats.h"
#include "metrics/truth.h"

namespace orchard::metrics {

struct CountOptions {
  int batch_size = 3;  // trees per batch (the paper uses 2-3)

  absl::Status Validate() const;
};

struct CountError {
  int estimated = 0;
  int truth = 0;  // observable true fruits
  int error = 0;  // estimated - truth
  int abs_error = 0;
  std::optional<double> abs_error_percent;  // 100 * abs_error / truth; empty when truth == 0
};

CountError MakeCountError(int estimated, int truth);

struct TreeBatch {
  std::vector<std::string> trees;
  CountError count;
};

struct SessionCounts {
  CountError total;
  std::vector<TreeBatch> batches;
  int trees_from_position = 0;     // estimates placed on the nearest tree (no or unknown `tree`)
  int estimated_without_tree = 0;  // estimates in no batch (no tree and no tree positions)
  int truth_without_tree = 0;      // observable true fruits in no batch
};

// Per-batch statistics over any set of batches (one session's or several sessions').
struct BatchSummary {
  SummaryStats abs_error;   // of the batches' absolute count errors
  double mean_truth = 0.0;  // mean observable true fruits per batch
  // 100 * mean absolute error / mean true count ("6.0 (8.0 %)" in the paper); empty when the
  // mean true count is 0.
  std::optional<double> mean_abs_error_percent;
};

// The total counts every estimate against every observable true fruit of the session. Batches:
// the trees of `trees` and of the true fruits, in natural id order (tree_batches.h). A true fruit
// belongs to its `tree`; an estimate to its `tree` when that names a known tree, otherwise to the
// tree whose position is nearest (horizontal distance, x-y) to `world_positions[i]` (the estimate
// in the world frame, from MatchSession).
SessionCounts CountSession(const std::vector<TruthTree>& trees, const TruthSession& truth,
                           const EstimatedSession& estimate,
                           const std::vector<Eigen::Vector3d>& world_positions,
                           const CountOptions& options);

BatchSummary SummarizeBatches(const std::vector<TreeBatch>& batches);

}  // namespace orchard::metrics
