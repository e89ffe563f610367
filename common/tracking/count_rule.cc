#include "tracking/count_rule.h"

#include <utility>

#include "base/status_macros.h"

namespace orchard::tracking {

absl::Status CountRuleOptions::Validate() const {
  if (min_consecutive_frames < 0) {
    return absl::InvalidArgumentError("count rule min_consecutive_frames must be >= 0");
  }
  return absl::OkStatus();
}

bool PassesCountRule(const Track& track, const CountRuleOptions& options) {
  return LongestConsecutiveRun(track) > options.min_consecutive_frames;
}

absl::StatusOr<CountSplit> ApplyCountRule(std::vector<Track> tracks,
                                          const CountRuleOptions& options) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  CountSplit split;
  split.report.tracks_in = static_cast<int64_t>(tracks.size());
  for (Track& track : tracks) {
    if (PassesCountRule(track, options)) {
      split.counted.push_back(std::move(track));
    } else {
      split.dropped.push_back(std::move(track));
    }
  }
  split.report.counted = static_cast<int64_t>(split.counted.size());
  split.report.dropped = static_cast<int64_t>(split.dropped.size());
  return split;
}

}  // namespace orchard::tracking
