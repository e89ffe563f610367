#pragma once

#include <Eigen/Core>
#include <vector>

#include "absl/status/statusor.h"
#include "trees/tree_layout.h"

namespace orchard::trees {

inline constexpr int kUnassigned = -1;

struct TreeAssignOptions {
  // Fruits farther than this (x-y) from every trunk stay unassigned.
  double max_distance_m = 0.8;

  absl::Status Validate() const;
};

// Index into `layout` of the nearest trunk in x-y for each fruit, or kUnassigned.
absl::StatusOr<std::vector<int>> AssignTrees(const std::vector<Eigen::Vector3d>& fruit_positions,
                                             const std::vector<TreeLayoutEntry>& layout,
                                             const TreeAssignOptions& options = {});

}  // namespace orchard::trees
