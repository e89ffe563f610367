#pragma once

// The session's end: tracks -> re-identification and the count rule -> sizes and centres ->
// bounded refinement -> trees -> fruits (METHOD.md B5-B9).

#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "fusion/observation.h"
#include "localize/localizer.h"
#include "tracking/track.h"

namespace orchard::localize {

struct AssemblyInput {
  geometry::CameraModel camera;
  std::vector<fusion::CameraView> views;  // every processed frame, frame order
  std::vector<tracking::Track> tracks;
  std::vector<Eigen::Vector3f> map_points;  // voxel map of the session (trunk detection)
  TreeLayout layout;
  Eigen::Vector2d session_start = Eigen::Vector2d::Zero();  // x-y of the first pose
  std::optional<geometry::Georeference> georeference;
  std::string georeference_note;  // why there is none
};

absl::StatusOr<LocalizeResult> AssembleFruits(const LocalizeOptions& options, AssemblyInput input,
                                              LocalizeSummary summary, const StageCallback& stage);

}  // namespace orchard::localize
