#pragma once

// Fragment merge (ours), between re-identification and the count rule: a small fruit seen in a
// few frames from each pass (or whose track broke) leaves short tracks that the count rule
// drops one by one, and whose footprints, a few pixels wide and centimetres off each other,
// re-identification cannot overlap. Here a short track (`is_short`: it fails the count rule on
// its own) joins the nearest track within `max_distance_m` (mean observation centroids), closest
// pairs first with a union-find; a merge whose groups share a frame, that would join two
// tracks that are not short, or (with `max_lateral_m`) whose masks do not lie where the other
// track's fruit projects, is refused. The count rule then sees the merged frames
// (CountRuleOptions::min_total_frames).

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/types/span.h"
#include "geometry/camera_model.h"
#include "tracking/track.h"

namespace orchard::tracking {

struct FragmentMergeOptions {
  double max_distance_m = 0.0;  // 0: off
  // Only fragments whose masks are small join: a mean equivalent diameter (of a disc of the
  // mask's area) of at most this many pixels (0: any size). Footprint IoU fails for masks a
  // few pixels across; larger fruit is left to re-identification.
  double max_mask_px = 0.0;
  // The merge runs only in a session whose masks are small: the median equivalent diameter of
  // all its masks at most this many pixels (0: every session). Larger fruit fragments less,
  // and its short tracks are partial views of fruit that is counted anyway.
  double max_session_mask_px = 0.0;
  // The same gate for a camera faster than the count rule's reference rate (0: every session).
  // A fruit in view for the same time leaves twice the frames at 10 Hz, and the short tracks the
  // merge would join there are mostly fruit seen too little to count.
  double fast_camera_max_session_mask_px = 0.0;
  // (ours) Pairs within reach of each other's mean centroid are ranked, and kept within reach,
  // by the distance between an observation's centroid and the other track's observation nearest
  // to it in time (the nearest such pair): from about the same viewpoint both see the same side
  // of a fruit, while mean centroids mix the two sides of a row. False: mean centroids. Left
  // off: the tuning seeds' sum of absolute session errors went from 24.0 to 22.6 points (events
  // 695 -> 685), the held-out seeds' from 25.4 to 25.6 (events 439 -> 440).
  bool nearest_in_time = false;
  // (ours) The identity check: a pair joins only when one track's fruit, seen in the other's
  // frames, lies where that track's masks are. The mean centroid of the track with more
  // observations with points is projected into each frame of the other; the pixel offset to the
  // mask's pixel centroid at the projected depth is a lateral distance in metres, and its median
  // must be at most this (0: off). The LiDAR centroid of a small mask scatters along the ray; its
  // pixel centroid does not. Needs the camera and views (GroupFragments).
  double max_lateral_m = 0.0;

  absl::Status Validate() const;
};

// The session gate in effect at this camera rate: fast_camera_max_session_mask_px above
// `reference_rate_hz` (the count rule's), max_session_mask_px otherwise.
FragmentMergeOptions AtFrameRate(FragmentMergeOptions options, double frame_rate_hz,
                                 double reference_rate_hz);

struct FragmentMergeResult {
  // Indices into the input, each group ascending, groups in the order of their first member;
  // every input index is in exactly one group.
  std::vector<std::vector<int>> groups;
  int64_t merges = 0;
  int64_t merges_blocked = 0;          // shared frames, or two tracks that are not short
  int64_t merges_refused_lateral = 0;  // the identity check (max_lateral_m)
};

// Mean equivalent diameter sqrt(4 area / pi) of the track's masks, pixels (0 when empty).
double MeanMaskDiameterPx(const Track& track);

// Median equivalent diameter of all masks of the tracks, pixels (0 when none).
double MedianMaskDiameterPx(absl::Span<const Track> tracks);
// Median apparent diameter of the fruit in metres: each mask's equivalent diameter at its depth
// (observations without depth left out; 0 when none). Partly hidden fruit reads small.
double MedianApparentDiameterM(absl::Span<const Track> tracks, double fx);
// Whether the merge runs on these tracks: max_distance_m > 0 and the session gate passes.
bool FragmentMergeActive(absl::Span<const Track> tracks, const FragmentMergeOptions& options);

// A track that fails the count rule on its own (`counted` false) and, with max_mask_px, has
// small masks.
bool IsFragment(const Track& track, bool counted, const FragmentMergeOptions& options);

// `centers`: one per track, nullopt for a track without points (never merged). `is_short`: the
// track fails the count rule (callers apply max_mask_px, see IsFragment).
// Fails with max_lateral_m set: the identity check needs the views (the overload below).
absl::StatusOr<FragmentMergeResult> GroupFragments(
    absl::Span<const Track> tracks, absl::Span<const std::optional<Eigen::Vector3d>> centers,
    const std::vector<bool>& is_short, const FragmentMergeOptions& options);
// With the identity check (options.max_lateral_m) in these views; `views` sorted by frame.
absl::StatusOr<FragmentMergeResult> GroupFragments(
    absl::Span<const Track> tracks, absl::Span<const std::optional<Eigen::Vector3d>> centers,
    const std::vector<bool>& is_short, const FragmentMergeOptions& options,
    const geometry::CameraModel& camera, absl::Span<const fusion::CameraView> views);

}  // namespace orchard::tracking
