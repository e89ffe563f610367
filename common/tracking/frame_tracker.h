#pragma once

// Frame-to-frame tracking (METHOD B4). For each active track, its recent LiDAR points (map
// frame) are projected into the new frame with that frame's pose; the footprint is compared
// with each new mask, c(i,j) = 1 - IoU, and the augmented matrix [C_IoU | C_u] (C_u: one column
// per track, every entry 1 - u) is solved with the Hungarian algorithm, so a track may stay
// unmatched. Assigned pairs with IoU < u are not matches. Unmatched observations start tracks.

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "fusion/observation.h"
#include "geometry/camera_model.h"
#include "tracking/projected_mask.h"
#include "tracking/track.h"
#include "tracking/tracking_stats.h"

namespace orchard::tracking {

struct TrackerOptions {
  double min_iou = 0.2;  // u
  // Paper: a track ends when unmatched in a frame (0). Ours: it may miss this many Steps.
  int max_missed_frames = 0;
  // A track whose recent observations have no LiDAR points is compared by its last mask (in
  // its own frame, unmoved); without this such a track cannot be matched.
  bool fallback_to_mask_iou = true;
  // The points of this many most recent observations that have points (map frame, so older
  // ones stay valid) form the projected footprint.
  int reference_observations = 1;
  // (ours) A footprint covering less than this fraction of the mask its points came from (one
  // or two LiDAR points on a small fruit project to a dot) is replaced by that mask, moved by the
  // image motion of its points' centroid. 0: footprints only (METHOD B4).
  double min_footprint_coverage = 0.0;
  // (ours) A track and a new mask, both with LiDAR points, match only when the new mask's point
  // centroid lies within this distance of the track's latest centroid (map frame): a fruit does
  // not move, and its neighbour in a cluster lies about a diameter away. 0: off. At 0.04 on the
  // tuning seeds: fewer duplicates (s11f 60 / 59 -> 54 / 47) but more fruit dropped piece by piece;
  // the sum of absolute session errors went from 24.0 to 25.5 points, so it stays off.
  double max_centroid_distance_m = 0.0;
  // (ours) The fragment merge's identity check, frame to frame: a track with LiDAR points and a
  // new mask match only when the track's mean point centroid (map frame), projected into the new
  // frame, lies within this distance (laterally, at its projected depth) of the mask's pixel
  // centroid. Along the ray a small mask's centroid scatters; across it, it does not. 0: off.
  double max_lateral_m = 0.0;
  FootprintOptions footprint;

  absl::Status Validate() const;
};

class FrameTracker {
 public:
  explicit FrameTracker(const TrackerOptions& options = {});

  // One frame: its pose and its observations (each with `frame == view.frame`; frames strictly
  // increasing over Steps). Masks that share a larger buffer are copied, so finished tracks
  // hold box-sized masks only.
  absl::Status Step(const geometry::CameraModel& camera, const fusion::CameraView& view,
                    std::vector<fusion::Observation> observations);

  // All tracks (ended and active), sorted by id, moved out; stats, views and the id counter
  // are kept, so Steps may go on (later tracks get new ids).
  std::vector<Track> Finish();

  // Poses of the frames seen, in Step order: re-identification projects into them.
  const std::vector<fusion::CameraView>& views() const { return views_; }
  const TrackerStats& stats() const { return stats_; }
  const TrackerOptions& options() const { return options_; }
  int num_active_tracks() const { return static_cast<int>(active_.size()); }

 private:
  struct ActiveTrack {
    Track track;
    int missed = 0;
  };

  void StartTrack(fusion::Observation observation);

  TrackerOptions options_;
  std::vector<ActiveTrack> active_;
  std::vector<Track> ended_;
  std::vector<fusion::CameraView> views_;
  TrackerStats stats_;
  int64_t next_id_ = 0;
};

}  // namespace orchard::tracking
