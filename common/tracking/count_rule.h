#pragma once

// The count rule (METHOD B5): a track counts only if seen in more than
// `min_consecutive_frames` consecutive frames.
// Two (ours) extensions, both off at 0:
// - `max_gap_frames`: a run goes on across up to this many frames without an observation (the
//   tracker may keep a track alive that long, TrackerOptions::max_missed_frames); the run's
//   length is the number of frames seen in it.
// - `reference_rate_hz`: the rule is meant at this camera rate; at a faster camera the frames a
//   passing track is seen in (min_consecutive_frames + 1) grow in proportion, so the rule asks
//   for the same time in view (a 10 Hz camera gives twice the frames of a 5 Hz one to every
//   track, false ones included): > 3 at 5 Hz is > 7 at 10 Hz.
// - `reference_speed_mps` (ours, 0: off): the rule is also meant at this walking speed. A slower
//   walk gives every track more frames as a faster camera does: a camera at the reference rate
//   carried at `speed` sees a track as one at reference_rate x reference_speed / speed would at
//   the reference speed. CountRate is the larger of that and the camera's own rate (not their
//   product: the two together asked too much of a 10 Hz camera at 0.75 m/s, see
//   LocalizeOptions::count). A walk slower than reference / kMaxWalkScale counts as that.
// - `min_total_frames` (ours, 0: off): a track also counts when seen in more than this many
//   frames in all, in runs of any length (scaled with the rate as the run). A fruit seen in two
//   frames from each side of a row, its fragments joined (tracking/fragment_merge.h), is seen in
//   four frames as METHOD's "more than 3 frames" asks, though in no run of three.
// - `filled_gap_frames` (ours, 0: off): a gap of at most this many frames between two of a
//   track's observations is the detector's miss, and its frames count as seen, in the run and
//   in the total.
// - `isolated_min_total_frames` with `isolated_min_distance_m` (ours, 0: off): a track that fails
//   the rule but is seen in more than this many frames in all (scaled with the rate as the run)
//   counts when no counted track's mean point centroid lies within that distance of its own. A
//   segmenter that loses a fruit every few frames leaves it many frames in short runs; a track
//   beside a counted one is more likely that fruit's piece than another fruit. Candidates are
//   taken by frames seen, most first, and each one counted keeps the next ones away.

#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tracking/track.h"
#include "tracking/tracking_stats.h"

namespace orchard::tracking {

inline constexpr double kMaxWalkScale = 2.0;

struct CountRuleOptions {
  int min_consecutive_frames = 3;  // counted when the longest run is strictly longer
  int max_gap_frames = 0;
  double reference_rate_hz = 0.0;
  double reference_speed_mps = 0.0;
  int min_total_frames = 0;
  int filled_gap_frames = 0;
  int isolated_min_total_frames = 0;
  double isolated_min_distance_m = 0.0;

  absl::Status Validate() const;
};

// The frame rate to give the rule for a camera at `frame_rate_hz` carried at `speed_mps` (<= 0:
// unknown: the camera's rate); needs reference_rate_hz and reference_speed_mps.
double CountRate(const CountRuleOptions& options, double frame_rate_hz, double speed_mps);

// The run a track must exceed at `frame_rate_hz` (<= 0: unknown, no scaling).
int RequiredRun(const CountRuleOptions& options, double frame_rate_hz);
// The frames in all a track must exceed (when min_total_frames > 0), scaled the same way.
int RequiredTotal(const CountRuleOptions& options, double frame_rate_hz);
// The frames in all an isolated track must exceed (when isolated_min_total_frames > 0).
int RequiredIsolatedTotal(const CountRuleOptions& options, double frame_rate_hz);

bool PassesCountRule(const Track& track, const CountRuleOptions& options = {},
                     double frame_rate_hz = 0.0);

struct CountSplit {
  std::vector<Track> counted;  // input order kept, then the isolated tracks counted
  std::vector<Track> dropped;
  CountRuleReport report;
};

absl::StatusOr<CountSplit> ApplyCountRule(std::vector<Track> tracks,
                                          const CountRuleOptions& options = {},
                                          double frame_rate_hz = 0.0);

}  // namespace orchard::tracking
