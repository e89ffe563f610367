#include "geometry/pose_interpolation.h"

#include <algorithm>

namespace orchard::geometry {

Pose InterpolatePose(const Pose& a, const Pose& b, double alpha) {
  const Eigen::Quaterniond qa(a.linear());
  const Eigen::Quaterniond qb(b.linear());
  const Eigen::Vector3d t = (1.0 - alpha) * a.translation() + alpha * b.translation();
  return MakePose(t, qa.slerp(alpha, qb));
}

Pose InterpolatePoseAt(const std::vector<StampedPose>& poses, double time_s) {
  if (poses.empty()) return Pose::Identity();
  if (time_s <= poses.front().time_s) return poses.front().pose;
  if (time_s >= poses.back().time_s) return poses.back().pose;
  const auto after = std::upper_bound(poses.begin(), poses.end(), time_s,
                                      [](double t, const StampedPose& p) { return t < p.time_s; });
  const auto before = after - 1;
  const double span = after->time_s - before->time_s;
  const double alpha = span > 0.0 ? (time_s - before->time_s) / span : 0.0;
  return InterpolatePose(before->pose, after->pose, alpha);
}

}  // namespace orchard::geometry
