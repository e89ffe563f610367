#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"

namespace orchard::trees {

// One tree: its id ("T01"), row ("R1") and trunk base position (map frame).
struct TreeLayoutEntry {
  std::string id;
  std::string row;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
};

struct LayoutOptions {
  // Consecutive trunks (sorted across the rows) farther apart than this start a new row.
  double row_gap_m = 1.5;
  // Along-row direction in the map's x-y plane. Unset: the axial mean of the trunks'
  // nearest-neighbour directions (trees stand closer along a row than across).
  std::optional<Eigen::Vector2d> along_row_direction;
  // Numbering starts at the trunk nearest this x-y point (the session start, where a walk
  // begins, as in the simulator): the along-row sign puts it first, the across-row sign puts
  // its row first.
  Eigen::Vector2d numbering_origin = Eigen::Vector2d::Zero();
  std::string id_prefix = "T";
  int id_digits = 2;
  std::string row_prefix = "R";

  absl::Status Validate() const;
};

// Names detected trunks like the simulator's trees: rows ordered across, trees along each row,
// ids numbered row-major from 1 ("T01".. in row "R1", then on in "R2"), so a walk started
// at the same corner gives the same ids. Errors: invalid options, non-finite trunks.
absl::StatusOr<std::vector<TreeLayoutEntry>> LayoutFromTrunks(
    const std::vector<Eigen::Vector3d>& trunks, const LayoutOptions& options = {});

// The unit along-row direction of the layout or trunk positions (see LayoutOptions).
Eigen::Vector2d AlongRowDirection(const std::vector<Eigen::Vector3d>& trunks);

}  // namespace orchard::trees
