#include "geometry/pose.h"

#include <cmath>

namespace orchard::geometry {

Pose MakePose(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation) {
  Pose pose = Pose::Identity();
  pose.linear() = rotation.normalized().toRotationMatrix();
  pose.translation() = translation;
  return pose;
}

Pose MakePoseXyzRpy(const Eigen::Vector3d& translation, double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return MakePose(translation, q);
}

Pose PoseFromMatrix(const Eigen::Matrix4d& matrix) {
  Pose pose = Pose::Identity();
  pose.linear() = Eigen::Quaterniond(matrix.topLeftCorner<3, 3>()).normalized().toRotationMatrix();
  pose.translation() = matrix.topRightCorner<3, 1>();
  return pose;
}

double YawOf(const Pose& pose) {
  const Eigen::Vector3d x_axis = pose.linear().col(0);
  return std::atan2(x_axis.y(), x_axis.x());
}

double WrapAngle(double angle_rad) { return std::atan2(std::sin(angle_rad), std::cos(angle_rad)); }

Pose GravityAligned(const Pose& pose) {
  return MakePoseXyzRpy(pose.translation(), 0.0, 0.0, YawOf(pose));
}

Eigen::Vector3d RotationDelta(const Pose& a, const Pose& b) {
  const Eigen::AngleAxisd delta(a.linear().transpose() * b.linear());
  return delta.axis() * delta.angle();
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return a.normalized().angularDistance(b.normalized());
}

}  // namespace orchard::geometry
