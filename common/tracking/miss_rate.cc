#include "tracking/miss_rate.h"

namespace orchard::tracking {

double GapCounts::OneMissedShare() const {
  const int64_t steps = next_frame + one_missed;
  return steps > 0 ? static_cast<double>(one_missed) / static_cast<double>(steps) : 0.0;
}

double GapCounts::MissRate() const {
  const double s = OneMissedShare();
  return s < 1.0 ? s / (1.0 - s) : 1.0;
}

GapCounts CountGaps(const std::vector<Track>& tracks, int min_observations) {
  GapCounts counts;
  for (const Track& track : tracks) {
    if (static_cast<int>(track.observations.size()) < min_observations) continue;
    ++counts.tracks;
    for (size_t i = 1; i < track.observations.size(); ++i) {
      const int64_t step = track.observations[i].frame - track.observations[i - 1].frame;
      counts.next_frame += step == 1;
      counts.one_missed += step == 2;
    }
  }
  return counts;
}

}  // namespace orchard::tracking
