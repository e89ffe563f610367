#pragma once

// The count rule (METHOD B5): a track counts only if seen in more than
// `min_consecutive_frames` consecutive frames.

#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "tracking/track.h"
#include "tracking/tracking_stats.h"

namespace orchard::tracking {

struct CountRuleOptions {
  int min_consecutive_frames = 3;  // counted when the longest run is strictly longer

  absl::Status Validate() const;
};

bool PassesCountRule(const Track& track, const CountRuleOptions& options = {});

struct CountSplit {
  std::vector<Track> counted;  // input order kept
  std::vector<Track> dropped;
  CountRuleReport report;
};

absl::StatusOr<CountSplit> ApplyCountRule(std::vector<Track> tracks,
                                          const CountRuleOptions& options = {});

}  // namespace orchard::tracking
