#pragma once

// A growing, time-sorted set of map_from_body poses with interpolation at any covered time.

#include <cstddef>
#include <deque>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/sensor_data.h"
#include "geometry/pose.h"

namespace orchard::fusion {

class Trajectory {
 public:
  // Inserts in time order; a sample with the stamp of an existing one replaces it.
  absl::Status Add(const PoseSample& sample);

  bool empty() const { return samples_.empty(); }
  size_t size() const { return samples_.size(); }
  // Stamps of the oldest and newest samples; 0 when empty.
  double first_stamp_s() const { return empty() ? 0.0 : samples_.front().stamp_s; }
  double latest_stamp_s() const { return empty() ? 0.0 : samples_.back().stamp_s; }
  // True when first_stamp_s() <= time_s <= latest_stamp_s().
  bool Covers(double time_s) const;

  // Linear in translation, slerp in rotation; OutOfRange when not covered.
  absl::StatusOr<geometry::Pose> At(double time_s) const;
  // Same, clamped to the first/last pose outside the covered span; identity when empty.
  geometry::Pose AtClamped(double time_s) const;

  // Drops samples no longer needed to interpolate at times >= time_s (keeps the last sample at
  // or before time_s).
  void DropBefore(double time_s);

  const std::deque<PoseSample>& samples() const { return samples_; }

 private:
  std::deque<PoseSample> samples_;
};

}  // namespace orchard::fusion
