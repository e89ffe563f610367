#pragma once

// Rectangular minimum-cost assignment (the Hungarian algorithm), our own implementation.
//
// Problem: a cost matrix of `rows` x `cols` (either may be larger). Some pairs are forbidden:
// entries equal to +infinity, and entries above `HungarianOptions::max_cost` (a gate). An
// assignment pairs rows with columns, each at most once, using allowed pairs only. The solver
// returns, among the assignments with the largest possible number of pairs, one of least total
// cost (maximum cardinality first, then minimum cost). Without forbidden pairs this is the
// classic rectangular problem: every row is assigned when rows <= cols, every column otherwise.
//
// Method: shortest augmenting paths with row/column potentials (Kuhn-Munkres in the
// Jonker-Volgenant formulation), O(min(n, m)^2 * max(n, m)) time, O(n * m) memory. Forbidden
// pairs are handled exactly, not with a large finite constant: costs are compared
// lexicographically as (number of forbidden pairs used, sum of allowed costs), so no rounding
// can trade a forbidden pair for cost, whatever the scale of the costs.
//
// Negative costs are allowed. NaN and -infinity are invalid input.

#include <Eigen/Core>
#include <limits>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"

namespace orchard::assignment {

// A cost that marks a forbidden pair.
inline constexpr double kForbidden = std::numeric_limits<double>::infinity();

struct HungarianOptions {
  // Pairs whose cost is above this value are forbidden (a gate); +infinity: none by value.
  double max_cost = std::numeric_limits<double>::infinity();

  absl::Status Validate() const;
};

struct Assignment {
  // For each row, the assigned column, or -1 when the row is not assigned.
  std::vector<int> row_to_col;
  // For each column, the assigned row, or -1.
  std::vector<int> col_to_row;
  // Sum of the costs of the assigned pairs (forbidden pairs are never assigned).
  double total_cost = 0.0;
  // Number of assigned pairs.
  int num_assigned = 0;
  // Report: number of forbidden entries in the matrix (infinite or above the gate).
  int num_forbidden = 0;
};

// `cost(i, j)`: the cost of assigning row i to column j.
absl::StatusOr<Assignment> SolveAssignment(const Eigen::MatrixXd& cost,
                                           const HungarianOptions& options = {});

// The same with a row-major matrix: `cost[i * cols + j]`; `cost.size()` must be rows * cols.
absl::StatusOr<Assignment> SolveAssignment(int rows, int cols, absl::Span<const double> cost,
                                           const HungarianOptions& options = {});

}  // namespace orchard::assignment
