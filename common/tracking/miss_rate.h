#pragma once

// The detector's miss rate in a session, from its tracks: a detector that misses a visible
// fruit with probability m per frame, independently, leaves one-frame gaps in the runs of a
// track. Of the steps between successive observations that are one or two frames long, the
// share of two-frame steps (one frame missed) is m (1 - m) / ((1 - m) + m (1 - m)) = m / (1 + m).
// In a short view it reads a little low: a two-frame step cannot start at the view's second-last
// frame (15 frames in view, m = 0.25: about 0.23).

#include <cstdint>
#include <vector>

#include "tracking/track.h"

namespace orchard::tracking {

struct GapCounts {
  int64_t next_frame = 0;  // steps to the next frame
  int64_t one_missed = 0;  // steps over exactly one frame
  int64_t tracks = 0;      // tracks that took part

  // one_missed / (next_frame + one_missed); 0 without steps.
  double OneMissedShare() const;
  // m from the share s = m / (1 + m): s / (1 - s); 0 without steps.
  double MissRate() const;
};

// The steps of tracks with at least `min_observations` observations (the short ones are mostly
// pieces and false detections).
GapCounts CountGaps(const std::vector<Track>& tracks, int min_observations);

}  // namespace orchard::tracking
