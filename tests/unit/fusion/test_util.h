#pragma once

#include "geometry/camera_model.h"

namespace orchard::fusion::testing {

// A distorted camera whose radtan model stays monotonic over the whole test range.
inline geometry::CameraModel DistortedCamera() {
  geometry::CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 500.0;
  camera.fy = 498.0;
  camera.cx = 322.5;
  camera.cy = 236.0;
  camera.k1 = -0.2;
  camera.k2 = 0.05;
  camera.p1 = 0.001;
  camera.p2 = -0.002;
  return camera;
}

}  // namespace orchard::fusion::testing
