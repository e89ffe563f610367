#include "geometry/camera_model.h"

#include <cmath>

#include "absl/strings/str_cat.h"

namespace orchard::geometry {

absl::Status CameraModel::Validate() const {
  if (width <= 0 || height <= 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera size must be positive, got ", width, "x", height));
  }
  if (!(fx > 0.0) || !(fy > 0.0)) {
    return absl::InvalidArgumentError("camera focal lengths must be positive");
  }
  if (!std::isfinite(cx) || !std::isfinite(cy) || !std::isfinite(k1) || !std::isfinite(k2) ||
      !std::isfinite(p1) || !std::isfinite(p2)) {
    return absl::InvalidArgumentError("camera parameters must be finite");
  }
  return absl::OkStatus();
}

CameraModel ScaledCamera(const CameraModel& camera, double factor) {
  CameraModel scaled = camera;
  scaled.width = static_cast<int>(std::lround(camera.width * factor));
  scaled.height = static_cast<int>(std::lround(camera.height * factor));
  scaled.fx = camera.fx * factor;
  scaled.fy = camera.fy * factor;
  scaled.cx = (camera.cx + 0.5) * factor - 0.5;
  scaled.cy = (camera.cy + 0.5) * factor - 0.5;
  return scaled;
}

Eigen::Vector2d Distort(const CameraModel& camera, const Eigen::Vector2d& normalized) {
  const double x = normalized.x();
  const double y = normalized.y();
  const double r2 = x * x + y * y;
  const double radial = 1.0 + camera.k1 * r2 + camera.k2 * r2 * r2;
  return {x * radial + 2.0 * camera.p1 * x * y + camera.p2 * (r2 + 2.0 * x * x),
          y * radial + camera.p1 * (r2 + 2.0 * y * y) + 2.0 * camera.p2 * x * y};
}

Eigen::Vector2d Undistort(const CameraModel& camera, const Eigen::Vector2d& distorted) {
  Eigen::Vector2d undistorted = distorted;
  for (int i = 0; i < 20; ++i) {
    const Eigen::Vector2d error = Distort(camera, undistorted) - distorted;
    undistorted -= error;
    if (error.squaredNorm() < 1e-24) break;
  }
  return undistorted;
}

std::optional<Eigen::Vector2d> Project(const CameraModel& camera, const Eigen::Vector3d& point,
                                       double min_depth) {
  if (point.z() <= min_depth) return std::nullopt;
  const Eigen::Vector2d d = Distort(camera, point.head<2>() / point.z());
  return Eigen::Vector2d(camera.fx * d.x() + camera.cx, camera.fy * d.y() + camera.cy);
}

Eigen::Vector3d Unproject(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  const Eigen::Vector2d distorted((pixel.x() - camera.cx) / camera.fx,
                                  (pixel.y() - camera.cy) / camera.fy);
  const Eigen::Vector2d n = Undistort(camera, distorted);
  return Eigen::Vector3d(n.x(), n.y(), 1.0).normalized();
}

bool InImage(const CameraModel& camera, const Eigen::Vector2d& pixel) {
  return pixel.x() >= -0.5 && pixel.y() >= -0.5 && pixel.x() < camera.width - 0.5 &&
         pixel.y() < camera.height - 0.5;
}

}  // namespace orchard::geometry
