#pragma once

// Tracks for the merge tests: one observation (no mask, no points) per frame.

#include <cstdint>

#include "tracking/track.h"

namespace orchard::tracking {

inline Track TrackOver(int64_t id, int64_t first, int64_t last) {
  Track track;
  track.id = id;
  for (int64_t f = first; f <= last; ++f) {
    fusion::Observation o;
    o.frame = f;
    track.observations.push_back(o);
  }
  return track;
}

}  // namespace orchard::tracking
