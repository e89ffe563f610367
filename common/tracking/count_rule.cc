#include "tracking/count_rule.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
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
  if (isolated_min_total_frames < 0 || !(isolated_min_distance_m >= 0.0)) {
    return absl::InvalidArgumentError(
        "count rule isolated_min_total_frames and isolated_min_distance_m must be >= 0");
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

// CountRuleOptions::isolated_min_total_frames: moves the isolated tracks from dropped to counted.
void CountIsolated(const CountRuleOptions& options, double frame_rate_hz, CountSplit& split) {
  const int required = RequiredIsolatedTotal(options, frame_rate_hz);
  std::vector<Eigen::Vector3d> taken;
  for (const Track& t : split.counted) {
    if (std::optional<Eigen::Vector3d> c = MeanCentroid(t)) taken.push_back(*c);
  }
  std::vector<std::pair<size_t, Eigen::Vector3d>> candidates;
  for (size_t i = 0; i < split.dropped.size(); ++i) {
    const Track& t = split.dropped[i];
    if (static_cast<int>(t.observations.size()) <= required) continue;
    if (std::optional<Eigen::Vector3d> c = MeanCentroid(t)) candidates.emplace_back(i, *c);
  }
  std::stable_sort(candidates.begin(), candidates.end(), [&](const auto& a, const auto& b) {
    return split.dropped[a.first].observations.size() > split.dropped[b.first].observations.size();
  });
  const double reach2 = options.isolated_min_distance_m * options.isolated_min_distance_m;
  std::vector<bool> counted(split.dropped.size(), false);
  for (const auto& [i, c] : candidates) {
    const bool near = std::any_of(taken.begin(), taken.end(), [&](const Eigen::Vector3d& p) {
      return (p - c).squaredNorm() <= reach2;
    });
    if (near) continue;
    counted[i] = true;
    taken.push_back(c);
  }
  std::vector<Track> dropped;
  for (size_t i = 0; i < split.dropped.size(); ++i) {
    if (counted[i]) {
      split.counted.push_back(std::move(split.dropped[i]));
      ++split.report.isolated;
    } else {
      dropped.push_back(std::move(split.dropped[i]));
    }
  }
  split.dropped = std::move(dropped);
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

int RequiredIsolatedTotal(const CountRuleOptions& options, double frame_rate_hz) {
  return Scaled(options.isolated_min_total_frames, options, frame_rate_hz);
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
  if (options.isolated_min_total_frames > 0 && options.isolated_min_distance_m > 0.0) {
    CountIsolated(options, frame_rate_hz, split);
  }
  split.report.counted = static_cast<int64_t>(split.counted.size());
  split.report.dropped = static_cast<int64_t>(split.dropped.size());
  return split;
}

}  // namespace orchard::tracking
