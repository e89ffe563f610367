#pragma once

// Per-session tracking summaries, as plain data (reported back with each job's result).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace orchard::tracking {

struct FrameTrackingStats {
  int64_t frame = 0;
  int observations = 0;
  int observations_without_points = 0;
  int active_tracks = 0;  // tracks offered to the assignment of this frame
  int matched = 0;        // observations linked to an existing track
  int started = 0;        // observations that started a new track
  int ended = 0;          // tracks that ended after this frame (unmatched too long)
};

struct TrackerStats {
  int64_t frames = 0;
  int64_t observations = 0;
  int64_t observations_without_points = 0;
  int64_t tracks_started = 0;
  int64_t matches = 0;
  // Candidate pairs with IoU in (0, u): overlapping but rejected (the augmented columns won).
  int64_t pairs_below_min_iou = 0;
  // Overlapping pairs left out by TrackerOptions::max_centroid_distance_m.
  int64_t pairs_beyond_centroid_distance = 0;
  // Overlapping pairs left out by TrackerOptions::max_lateral_m.
  int64_t pairs_beyond_lateral = 0;
  std::vector<FrameTrackingStats> per_frame;
};

struct CountRuleReport {
  int64_t tracks_in = 0;
  int64_t counted = 0;  // isolated ones included
  int64_t dropped = 0;
  int64_t isolated = 0;  // counted by CountRuleOptions::isolated_min_total_frames
};

struct ReidReport {
  int64_t tracks_in = 0;
  int64_t tracks_without_position = 0;
  int64_t pairs_within_distance = 0;
  int64_t pairs_sharing_frames = 0;      // rejected by condition (2) before projection
  int64_t pairs_tested = 0;              // disjoint frames: IoU computed or pruned
  int64_t pairs_pruned = 0;              // of those, apart in every view (IoU 0, not projected)
  int64_t pairs_above_iou = 0;           // condition (1) held
  int64_t pairs_refused_lateral = 0;     // of those, refused by the identity check
  int64_t merges_blocked_by_frames = 0;  // (1) held but earlier merges made the frames overlap
  int64_t merges = 0;
  int64_t tracks_out = 0;
  std::vector<std::pair<int64_t, int64_t>> merged;  // (kept id, absorbed id), in merge order
};

struct TrackingSummary {
  TrackerStats tracker;
  ReidReport reid;
  CountRuleReport count_rule;
};

// One line for logs: frames, observations, tracks started, matches, merges, counted, dropped.
std::string ToString(const TrackingSummary& summary);

}  // namespace orchard::tracking
