#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/camera_model.h"
#include "geometry/pose.h"
#include "knobs.h"
#include "lighting.h"
#include "orchard_model.h"
#include "ray_caster.h"
#include "session_world.h"

namespace orchard::sim {

// How much of one fruit one frame shows.
struct FruitView {
  int fruit = -1;
  int visible_px = 0;  // pixels where the fruit is the first surface
  int full_px = 0;     // pixels it would cover with nothing in front of it
  Eigen::Vector2d center_px = Eigen::Vector2d::Zero();
  double depth_m = 0.0;
};

struct CameraFrame {
  cv::Mat rgb;                   // CV_8UC3, RGB order
  cv::Mat fruit_labels;          // CV_32S: fruit index of the first surface, -1 elsewhere
  cv::Mat materials;             // CV_8U: Material of the first surface
  std::vector<FruitView> views;  // fruits in view with full_px > 0, by fruit index
};

class CameraRenderer {
 public:
  CameraRenderer(const geometry::CameraModel& camera, const SimKnobs& knobs,
                 const OrchardModel& model, const SessionWorld& world, const Lighting& light);

  // `world_from_camera_motion` is the camera pose at the start and end of the exposure
  // (for motion blur); the image is rendered at `world_from_camera`.
  CameraFrame Render(const RayCaster& caster, const geometry::Pose& world_from_camera,
                     const geometry::Pose& exposure_start, const geometry::Pose& exposure_end,
                     uint64_t noise_key) const;

  const geometry::CameraModel& camera() const { return camera_; }

 private:
  Eigen::Vector3d Shade(const Hit& hit, const Eigen::Vector3d& point, const Eigen::Vector3d& ray,
                        uint64_t pixel_key) const;
  double SunVisibility(const Eigen::Vector3d& point) const;
  bool InsideCanopy(const Eigen::Vector3d& point) const;
  void CountViews(const geometry::Pose& world_from_camera, CameraFrame& frame) const;

  geometry::CameraModel camera_;
  const SimKnobs& knobs_;
  const OrchardModel& model_;
  const SessionWorld& world_;
  Lighting light_;
  std::vector<Eigen::Vector3d> rays_;  // unit ray per pixel, camera frame
};

}  // namespace orchard::sim
