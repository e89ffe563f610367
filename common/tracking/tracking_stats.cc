#include "tracking/tracking_stats.h"

#include "absl/strings/str_cat.h"

namespace orchard::tracking {

std::string ToString(const TrackingSummary& summary) {
  const TrackerStats& t = summary.tracker;
  const double matched_per_frame = t.frames > 0 ? static_cast<double>(t.matches) / t.frames : 0.0;
  return absl::StrCat("frames ", t.frames, ", observations ", t.observations, " (",
                      t.observations_without_points, " without points), tracks started ",
                      t.tracks_started, ", matched per frame ", matched_per_frame,
                      ", re-id merges ", summary.reid.merges, " of ", summary.reid.pairs_tested,
                      " pairs tested, counted ", summary.count_rule.counted,
                      ", dropped by the count rule ", summary.count_rule.dropped);
}

}  // namespace orchard::tracking
