#pragma once

#include <ceres/rotation.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::refinement {

// Pixel of a camera-frame point through the pinhole-radtan model (geometry::Project, templated).
template <typename T>
void ProjectRadtan(const geometry::CameraModel& camera, const T* point_camera, T* pixel) {
  const T x = point_camera[0] / point_camera[2];
  const T y = point_camera[1] / point_camera[2];
  const T r2 = x * x + y * y;
  const T radial = 1.0 + camera.k1 * r2 + camera.k2 * r2 * r2;
  const T xd = x * radial + 2.0 * camera.p1 * x * y + camera.p2 * (r2 + 2.0 * x * x);
  const T yd = y * radial + camera.p1 * (r2 + 2.0 * y * y) + 2.0 * camera.p2 * x * y;
  pixel[0] = camera.fx * xd + camera.cx;
  pixel[1] = camera.fy * yd + camera.cy;
}

// sqrt(a_ij) (x_ij - proj(T0_i * D_i, X_j)), where D_i = [R(w_i), t_i] is the camera-frame
// correction of the odometry pose T0_i (map_from_camera), parameterised as
// delta = (w (rotation vector), t).
class ReprojectionCost {
 public:
  ReprojectionCost(const geometry::CameraModel& camera, const geometry::Pose& map_from_camera,
                   const Eigen::Vector2d& pixel, double weight, double min_depth)
      : camera_(camera),
        camera_from_map_(map_from_camera.inverse()),
        pixel_(pixel),
        sqrt_weight_(std::sqrt(weight)),
        min_depth_(min_depth) {}

  template <typename T>
  bool operator()(const T* position_map, const T* delta, T* residual) const {
    const Eigen::Matrix<T, 3, 1> x(position_map[0], position_map[1], position_map[2]);
    const Eigen::Matrix<T, 3, 1> q =
        camera_from_map_.linear().cast<T>() * x + camera_from_map_.translation().cast<T>();
    const T shifted[3] = {q[0] - delta[3], q[1] - delta[4], q[2] - delta[5]};
    const T inverse_rotation[3] = {-delta[0], -delta[1], -delta[2]};
    T point_camera[3];
    ceres::AngleAxisRotatePoint(inverse_rotation, shifted, point_camera);
    if (point_camera[2] < T(min_depth_)) return false;
    T pixel[2];
    ProjectRadtan(camera_, point_camera, pixel);
    residual[0] = sqrt_weight_ * (pixel[0] - pixel_.x());
    residual[1] = sqrt_weight_ * (pixel[1] - pixel_.y());
    return true;
  }

 private:
  geometry::CameraModel camera_;
  geometry::Pose camera_from_map_;
  Eigen::Vector2d pixel_;
  double sqrt_weight_;
  double min_depth_;
};

// Keeps a pose correction near zero: delta / sigma * pixel_sigma.
struct PosePriorCost {
  double rotation_scale;     // pixel_sigma / rotation_sigma
  double translation_scale;  // pixel_sigma / translation_sigma

  template <typename T>
  bool operator()(const T* delta, T* residual) const {
    for (int k = 0; k < 3; ++k) residual[k] = rotation_scale * delta[k];
    for (int k = 3; k < 6; ++k) residual[k] = translation_scale * delta[k];
    return true;
  }
};

// The refined map_from_camera of a pose correction delta.
inline geometry::Pose ApplyDelta(const geometry::Pose& map_from_camera, const double* delta) {
  const Eigen::Vector3d w(delta[0], delta[1], delta[2]);
  geometry::Pose correction = geometry::Pose::Identity();
  const double angle = w.norm();
  if (angle > 0.0) correction.linear() = Eigen::AngleAxisd(angle, w / angle).toRotationMatrix();
  correction.translation() = Eigen::Vector3d(delta[3], delta[4], delta[5]);
  return map_from_camera * correction;
}

}  // namespace orchard::refinement
