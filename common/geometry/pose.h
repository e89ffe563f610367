#pragma once

#include <Eigen/Geometry>

namespace orchard::geometry {

using Pose = Eigen::Isometry3d;

Pose MakePose(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation);
// Rotation about z by yaw, then about y by pitch, then about x by roll (ZYX order).
Pose MakePoseXyzRpy(const Eigen::Vector3d& translation, double roll, double pitch, double yaw);
Pose PoseFromMatrix(const Eigen::Matrix4d& matrix);
// Yaw (rotation about z) of the pose's x axis projected on the ground plane.
double YawOf(const Pose& pose);
// The angle in (-pi, pi].
double WrapAngle(double angle_rad);
// Keeps only translation and yaw: a gravity-aligned version of the pose.
Pose GravityAligned(const Pose& pose);
// Rotation vector (axis * angle) and translation of `b` relative to `a`.
Eigen::Vector3d RotationDelta(const Pose& a, const Pose& b);
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b);

}  // namespace orchard::geometry
