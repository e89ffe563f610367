#include "fusion/trajectory.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "geometry/pose_interpolation.h"

namespace orchard::fusion {
namespace {

bool StampBefore(const PoseSample& sample, double time_s) { return sample.stamp_s < time_s; }

}  // namespace

absl::Status Trajectory::Add(const PoseSample& sample) {
  if (!std::isfinite(sample.stamp_s)) {
    return absl::InvalidArgumentError("pose stamp must be finite");
  }
  if (!sample.map_from_body.matrix().allFinite()) {
    return absl::InvalidArgumentError(absl::StrCat("pose at ", sample.stamp_s, " is not finite"));
  }
  if (samples_.empty() || sample.stamp_s > samples_.back().stamp_s) {
    samples_.push_back(sample);
    return absl::OkStatus();
  }
  const auto at = std::lower_bound(samples_.begin(), samples_.end(), sample.stamp_s, StampBefore);
  if (at != samples_.end() && at->stamp_s == sample.stamp_s) {
    *at = sample;
  } else {
    samples_.insert(at, sample);
  }
  return absl::OkStatus();
}

bool Trajectory::Covers(double time_s) const {
  return !samples_.empty() && time_s >= samples_.front().stamp_s &&
         time_s <= samples_.back().stamp_s;
}

absl::StatusOr<geometry::Pose> Trajectory::At(double time_s) const {
  if (!Covers(time_s)) {
    return absl::OutOfRangeError(absl::StrCat("time ", time_s, " outside the trajectory [",
                                              first_stamp_s(), ", ", latest_stamp_s(), "]"));
  }
  return AtClamped(time_s);
}

geometry::Pose Trajectory::AtClamped(double time_s) const {
  if (samples_.empty()) return geometry::Pose::Identity();
  if (time_s <= samples_.front().stamp_s) return samples_.front().map_from_body;
  if (time_s >= samples_.back().stamp_s) return samples_.back().map_from_body;
  const auto after =
      std::upper_bound(samples_.begin(), samples_.end(), time_s,
                       [](double t, const PoseSample& sample) { return t < sample.stamp_s; });
  const auto before = after - 1;
  const double span = after->stamp_s - before->stamp_s;
  const double alpha = span > 0.0 ? (time_s - before->stamp_s) / span : 0.0;
  return geometry::InterpolatePose(before->map_from_body, after->map_from_body, alpha);
}

void Trajectory::DropBefore(double time_s) {
  const auto first_after =
      std::upper_bound(samples_.begin(), samples_.end(), time_s,
                       [](double t, const PoseSample& sample) { return t < sample.stamp_s; });
  if (first_after == samples_.begin()) return;
  samples_.erase(samples_.begin(), first_after - 1);
}

}  // namespace orchard::fusion
