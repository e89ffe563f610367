#include "trees/tree_assignment.h"

#include <cmath>
#include <limits>

#include "base/status_macros.h"

namespace orchard::trees {

absl::Status TreeAssignOptions::Validate() const {
  if (!(max_distance_m > 0.0)) return absl::InvalidArgumentError("max_distance_m must be > 0");
  return absl::OkStatus();
}

absl::StatusOr<std::vector<int>> AssignTrees(const std::vector<Eigen::Vector3d>& fruit_positions,
                                             const std::vector<TreeLayoutEntry>& layout,
                                             const TreeAssignOptions& options) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  for (const TreeLayoutEntry& tree : layout) {
    if (!tree.position.allFinite()) {
      return absl::InvalidArgumentError("tree positions must be finite");
    }
  }
  std::vector<int> assignment(fruit_positions.size(), kUnassigned);
  const double max2 = options.max_distance_m * options.max_distance_m;
  for (size_t f = 0; f < fruit_positions.size(); ++f) {
    if (!fruit_positions[f].allFinite()) continue;
    double best = std::numeric_limits<double>::infinity();
    for (size_t t = 0; t < layout.size(); ++t) {
      const double d2 = (fruit_positions[f] - layout[t].position).head<2>().squaredNorm();
      if (d2 < best) {
        best = d2;
        assignment[f] = static_cast<int>(t);
      }
    }
    if (best > max2) assignment[f] = kUnassigned;
  }
  return assignment;
}

}  // namespace orchard::trees
