#pragma once

// Re-identification (METHOD B7): a fruit lost and re-tracked gives two tracks. For each track
// and its neighbours within `max_distance_m`, both tracks' 3D points are projected into the
// same images and the tracks merge when (1) the mean IoU of the two footprints exceeds
// `min_iou` and (2) their frame sets are disjoint, also after earlier merges.
//
// Images (ours): for a pair (a, b), the `views_per_side` frames of a nearest in time to b's
// frames and the `views_per_side` frames of b nearest to a: where the fruit was last seen by
// one track and first seen by the other, so the viewpoint and the odometry are closest to both.
// Candidate pairs are merged best IoU first with a union-find; a merge whose components already
// share a frame is refused. Neighbours come from a hash grid of cell size max_distance_m.

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "fusion/observation.h"
#include "geometry/camera_model.h"
#include "tracking/projected_mask.h"
#include "tracking/track.h"
#include "tracking/tracking_stats.h"

namespace orchard::tracking {

struct ReidOptions {
  double max_distance_m = 0.10;
  double min_iou = 0.3;  // merge when the mean IoU is strictly above
  bool enabled = true;
  int views_per_side = 2;
  // Pairs are scored on this many threads (the result does not depend on it).
  int threads = 1;
  // Each track's pooled observation points are subsampled to at most this many.
  int max_points_per_track = 2000;
  // Skip the projection of a pair whose points' bounding boxes, projected and grown by what a
  // footprint can grow, are apart in every chosen view: its IoU is 0, so the merges do not
  // change (reidentify_test compares both); only time is saved. The bound allows 5 % for lens
  // distortion: turn it off for a strongly distorted (fisheye) camera.
  bool prune_by_bounds = true;
  // (ours) The identity check of the fragment merge (PairLateralOffsetM): a pair above min_iou
  // merges only when the better-seen track's position, projected into the other's frames, lies
  // within this many metres (laterally) of its masks. 0: off.
  double max_lateral_m = 0.0;
  // (ours) Only pairs whose shorter track has at most this many observations get that check (a
  // refused short track is left to the fragment merge, which checks identity too); 0: every pair.
  int lateral_max_observations = 0;
  FootprintOptions footprint;

  absl::Status Validate() const;
};

struct ReidResult {
  // Merged tracks (observations frame-sorted; id: the smallest id of the merged tracks), in the
  // input order of their first member; unmerged tracks unchanged.
  std::vector<Track> tracks;
  ReidReport report;
};

// `views`: the session's camera poses, sorted by frame (FrameTracker::views()). `positions`:
// one per track (e.g. refined positions), or empty to use each track's mean observation
// centroid; a track with neither is never merged.
absl::StatusOr<ReidResult> Reidentify(const geometry::CameraModel& camera,
                                      absl::Span<const fusion::CameraView> views,
                                      std::vector<Track> tracks, const ReidOptions& options = {},
                                      absl::Span<const Eigen::Vector3d> positions = {});

// The mean footprint IoU of two tracks over the views chosen as above; nullopt when no chosen
// view has a pose in `views` or neither footprint lands in any of them.
std::optional<double> ReidIoU(const geometry::CameraModel& camera,
                              absl::Span<const fusion::CameraView> views, const Track& a,
                              const Track& b, const ReidOptions& options = {});

}  // namespace orchard::tracking
