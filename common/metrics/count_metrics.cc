#include "metrics/count_metrics.h"

#include <cstdlib>
#include <map>

#include "absl/strings/str_cat.h"
#include "metrics/tree_batches.h"

namespace orchard::metrics {
namespace {

// Index of the tree nearest to `p` in x-y among trees with a known position, or -1.
int NearestTree(const std::vector<TruthTree>& trees, const Eigen::Vector3d& p) {
  int best = -1;
  double best_d2 = 0.0;
  for (int t = 0; t < static_cast<int>(trees.size()); ++t) {
    const double d2 = (trees[t].position.head<2>() - p.head<2>()).squaredNorm();
    if (best < 0 || d2 < best_d2) {
      best = t;
      best_d2 = d2;
    }
  }
  return best;
}

}  // namespace

absl::Status CountOptions::Validate() const {
  if (batch_size < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("counts: batch_size must be >= 1, not ", batch_size));
  }
  return absl::OkStatus();
}

CountError MakeCountError(int estimated, int truth) {
  CountError c;
  c.estimated = estimated;
  c.truth = truth;
  c.error = estimated - truth;
  c.abs_error = std::abs(c.error);
  if (truth > 0) c.abs_error_percent = 100.0 * c.abs_error / truth;
  return c;
}

SessionCounts CountSession(const std::vector<TruthTree>& trees, const TruthSession& truth,
                           const EstimatedSession& estimate,
                           const std::vector<Eigen::Vector3d>& world_positions,
                           const CountOptions& options) {
  SessionCounts result;
  std::vector<std::string> tree_ids;
  for (const TruthTree& t : trees) tree_ids.push_back(t.id);
  for (const TruthFruit& f : truth.fruits) {
    if (!f.tree.empty()) tree_ids.push_back(f.tree);
  }
  const std::vector<std::vector<std::string>> batch_trees =
      MakeTreeBatches(tree_ids, options.batch_size);
  std::map<std::string, int> batch_of_tree;
  for (int b = 0; b < static_cast<int>(batch_trees.size()); ++b) {
    for (const std::string& id : batch_trees[b]) batch_of_tree[id] = b;
  }
  std::vector<int> estimated(batch_trees.size(), 0), observable(batch_trees.size(), 0);

  int truth_observable = 0;
  for (const TruthFruit& f : truth.fruits) {
    if (!f.observable) continue;
    ++truth_observable;
    const auto it = batch_of_tree.find(f.tree);
    if (it == batch_of_tree.end()) {
      ++result.truth_without_tree;
    } else {
      ++observable[it->second];
    }
  }
  for (size_t i = 0; i < estimate.fruits.size(); ++i) {
    auto it = batch_of_tree.find(estimate.fruits[i].tree);
    if (it == batch_of_tree.end()) {
      const int nearest = i < world_positions.size() ? NearestTree(trees, world_positions[i]) : -1;
      if (nearest >= 0) {
        ++result.trees_from_position;
        it = batch_of_tree.find(trees[nearest].id);
      }
    }
    if (it == batch_of_tree.end()) {
      ++result.estimated_without_tree;
    } else {
      ++estimated[it->second];
    }
  }
  result.total = MakeCountError(static_cast<int>(estimate.fruits.size()), truth_observable);
  for (size_t b = 0; b < batch_trees.size(); ++b) {
    result.batches.push_back({batch_trees[b], MakeCountError(estimated[b], observable[b])});
  }
  return result;
}

BatchSummary SummarizeBatches(const std::vector<TreeBatch>& batches) {
  BatchSummary s;
  std::vector<double> errors;
  double truth = 0.0;
  for (const TreeBatch& b : batches) {
    errors.push_back(b.count.abs_error);
    truth += b.count.truth;
  }
  s.abs_error = Summarize(errors);
  if (!batches.empty()) s.mean_truth = truth / static_cast<double>(batches.size());
  if (s.mean_truth > 0.0) s.mean_abs_error_percent = 100.0 * s.abs_error.mean / s.mean_truth;
  return s;
}

}  // namespace orchard::metrics
