#pragma once

// Trees for the session's fruits (METHOD.md B9): the imported layout (aligned to the trunks of
// this session's LiDAR map when it was imported in another session's frame) or, without one,
// the detected trunks named along the rows.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "localize/localizer.h"

namespace orchard::localize {

struct TreeStepResult {
  std::vector<LocalizedTree> trees;
  std::vector<std::string> fruit_tree;  // per fruit: tree id or empty
  int trunks_detected = 0;
  // "imported", "imported+aligned", "imported+gps", "imported+gps+aligned", "detected", "none"
  std::string source;
  std::vector<std::string> warnings;
};

// `session_start`: x-y where the walk began (detected trees are numbered from the trunk
// nearest it). `georeference` (may be null; `georeference_note` then says why) places a
// lat/lon layout in the session's map.
absl::StatusOr<TreeStepResult> AssignFruitTrees(
    const LocalizeOptions& options, const std::vector<Eigen::Vector3f>& map_points,
    const TreeLayout& layout, const std::vector<Eigen::Vector3d>& positions,
    const Eigen::Vector2d& session_start, const geometry::Georeference* georeference = nullptr,
    const std::string& georeference_note = "");

}  // namespace orchard::localize
