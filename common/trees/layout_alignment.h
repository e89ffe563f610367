#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "absl/status/statusor.h"
#include "trees/tree_layout.h"

namespace orchard::trees {

struct AlignOptions {
  // Layout trees farther than this from their nearest detected trunk are not matched.
  double gate_m = 0.5;
  int max_iterations = 30;
  double convergence_m = 1e-5;  // stop when the translation and yaw*range change less
  int min_matches = 2;

  absl::Status Validate() const;
};

struct LayoutAlignment {
  // detected_from_layout in x-y: x, y, yaw (radians), and as a 2D isometry.
  double x = 0.0, y = 0.0, yaw = 0.0;
  Eigen::Isometry2d transform = Eigen::Isometry2d::Identity();
  std::vector<TreeLayoutEntry> aligned;  // the layout moved onto the trunks (z unchanged)
  std::vector<int> matched_trunk;        // per layout tree: its detected trunk, or -1
  int matches = 0;
  double rms_m = 0.0;  // x-y residual over the matches
  int iterations = 0;
  bool converged = false;
};

// 2D rigid fit of a layout (e.g. imported in another session's frame) to detected trunks:
// nearest-neighbour ICP from identity with a distance gate, closed-form (Kabsch) steps. ICP
// from identity only finds the right alignment when the layout is off by less than about
// half a tree spacing (otherwise it locks on a neighbour one tree over). Errors: invalid
// options, fewer than min_matches matched trees.
absl::StatusOr<LayoutAlignment> AlignLayoutToTrunks(const std::vector<TreeLayoutEntry>& layout,
                                                    const std::vector<Eigen::Vector3d>& trunks,
                                                    const AlignOptions& options = {});

}  // namespace orchard::trees
