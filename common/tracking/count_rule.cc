#include "tracking/count_rule.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "base/status_macros.h"

namespace orchard::tracking {

absl::Status CountRuleOptions::Validate() const {
  if (min_consecutive_frames < 0) {
    return absl::InvalidArgumentError("count rule min_consecutive_frames must be >= 0");
  }
  if (max_gap_frames < 0) {
    return absl::InvalidArgumentError("count rule max_gap_frames must be >= 0");
  }
  if (min_total_frames < 0) {
    return absl::InvalidArgumentError("count rule min_total_frames must be >= 0");
  }
  if (filled_gap_frames < 0) {
    return absl::InvalidArgumentError("count rule filled_gap_frames must be >= 0");
  }
  if (!(reference_rate_hz >= 0.0)) {
    return absl::InvalidArgumentError("count rule reference_rate_hz must be >= 0");
  }
  if (!(reference_speed_mps >= 0.0)) {
    return absl::InvalidArgumentError("count rule reference_speed_mps must be >= 0");
  }
  return absl::OkStatus();
}

namespace {

// The frames a passing track is seen in, (minimum + 1), scale with the rate: the same time in
// view.
int Scaled(int minimum, const CountRuleOptions& options, double frame_rate_hz) {
  if (options.reference_rate_hz <= 0.0 || !(frame_rate_hz > options.reference_rate_hz)) {
    return minimum;
  }
  const double seen = (minimum + 1) * frame_rate_hz / options.reference_rate_hz;
  return static_cast<int>(std::lround(seen)) - 1;
}

}  // namespace

double CountRate(const CountRuleOptions& options, double frame_rate_hz, double speed_mps) {
  if (options.reference_speed_mps <= 0.0 || options.reference_rate_hz <= 0.0 ||
      !(speed_mps > 0.0) || speed_mps >= options.reference_speed_mps) {
    return frame_rate_hz;
  }
  // A rig that stands still for most of the session must not ask for endless frames.
  const double speed = std::max(speed_mps, options.reference_speed_mps / kMaxWalkScale);
  return std::max(frame_rate_hz, options.reference_rate_hz * options.reference_speed_mps / speed);
}

int RequiredRun(const CountRuleOptions& options, double frame_rate_hz) {
  return Scaled(options.min_consecutive_frames, options, frame_rate_hz);
}

int RequiredTotal(const CountRuleOptions& options, double frame_rate_hz) {
  return Scaled(options.min_total_frames, options, frame_rate_hz);
}

bool PassesCountRule(const Track& track, const CountRuleOptions& options, double frame_rate_hz) {
  const int fill = options.filled_gap_frames;
  int run = LongestConsecutiveRun(track, options.max_gap_frames);
  if (fill > 0) run = std::max(run, LongestFilledRun(track, fill));
  if (run > RequiredRun(options, frame_rate_hz)) return true;
  if (options.min_total_frames <= 0) return false;
  const int total =
      static_cast<int>(track.observations.size()) + (fill > 0 ? MissedFrames(track, fill) : 0);
  return total > RequiredTotal(options, frame_rate_hz);
}

absl::StatusOr<CountSplit> ApplyCountRule(std::vector<Track> tracks,
                                          const CountRuleOptions& options, double frame_rate_hz) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  CountSplit split;
  split.report.tracks_in = static_cast<int64_t>(tracks.size());
  for (Track& track : tracks) {
    if (PassesCountRule(track, options, frame_rate_hz)) {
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
