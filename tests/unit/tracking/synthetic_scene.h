#pragma once

// A synthetic scene for the tracking tests: spheres (fruits) in front of a camera that
// translates sideways along map x (camera axes = map axes: x right, y down, z forward).
// Masks are the exact projections (per-pixel ray-sphere test); points are samples of the
// sphere surface facing the camera.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <vector>

#include "fusion/observation.h"
#include "geometry/camera_model.h"

namespace orchard::tracking::testing {

struct Sphere {
  Eigen::Vector3d center = Eigen::Vector3d(0.0, 0.0, 1.2);
  double radius = 0.035;
};

geometry::CameraModel TestCamera();
// Camera at (x0 + step * frame, 0, 0).
fusion::CameraView ViewAt(int64_t frame, double x0 = -0.3, double step = 0.08);

// The observation of `sphere` from `view`, or an observation with area_px == 0 when none of it
// is in the image. `surface_points`: samples on the whole sphere (only those facing the camera
// are kept); 0 gives an observation without points.
fusion::Observation Observe(const geometry::CameraModel& camera, const fusion::CameraView& view,
                            const Sphere& sphere, int surface_points = 400);

// Surface samples of the sphere facing a camera at `eye`.
std::vector<Eigen::Vector3f> FacingPoints(const Sphere& sphere, const Eigen::Vector3d& eye,
                                          int surface_points);

// A whole walk: `frames` frames; `detected(fruit, frame)` says whether the detector reports that
// fruit (when visible). Observations of a frame are in a shuffled order; `truth[frame][k]` is the
// fruit of observation k of that frame.
struct Walk {
  std::vector<fusion::CameraView> views;
  std::vector<std::vector<fusion::Observation>> observations;
  std::vector<std::vector<int>> truth;
};
Walk MakeWalk(const geometry::CameraModel& camera, const std::vector<Sphere>& fruits, int frames,
              const std::function<bool(int fruit, int frame)>& detected, double x0 = -0.3,
              double step = 0.08);

}  // namespace orchard::tracking::testing
