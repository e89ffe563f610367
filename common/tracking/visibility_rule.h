#pragma once

// The visibility rule (ours): how many of a track's observations show at least a given share of
// the fruit: the mask area over the disc of the fruit's diameter at the observation's depth.
// A fruit seen only through gaps in the leaves (every mask a sliver of it) has none.

#include <vector>

#include "tracking/track.h"

namespace orchard::tracking {

// Observations without depth (no LiDAR points) never count. With `filled_gap_frames` > 0, the
// frames of a gap of at most that many between two successive well-seen observations count too:
// the fruit was in view on both sides, and the detector missed it.
int WellSeenObservations(const Track& track, double diameter_m, double fx, double min_fraction,
                         int filled_gap_frames = 0);

// `fraction` x the median of `diameters_m` (0 when empty): a floor for the rule's diameter, as a
// fruit seen only in part is sized small from that part and its slivers would look whole.
double DiameterFloor(std::vector<double> diameters_m, double fraction);

}  // namespace orchard::tracking
