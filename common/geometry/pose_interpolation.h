#pragma once

#include <vector>

#include "geometry/pose.h"

namespace orchard::geometry {

// Linear in translation, slerp in rotation; alpha = 0 gives a, alpha = 1 gives b.
Pose InterpolatePose(const Pose& a, const Pose& b, double alpha);

struct StampedPose {
  double time_s = 0.0;
  Pose pose = Pose::Identity();
};

// Pose at `time_s` from poses sorted by time; clamps outside the covered interval.
Pose InterpolatePoseAt(const std::vector<StampedPose>& poses, double time_s);

}  // namespace orchard::geometry
