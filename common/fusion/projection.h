#pragma once

// Projection of many map points into one camera, as tight loops over SoA float arrays.

#include <cstdint>
#include <vector>

#include "absl/status/status.h"
#include "fusion/point_cloud.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::fusion {

struct ProjectionOptions {
  double min_depth_m = 0.3;
  double max_depth_m = 8.0;
  // Margin around the image, in pixels, of the frustum test before distortion; points outside it
  // are dropped even where radtan would fold them back into the image.
  double frustum_margin_px = 16.0;

  absl::Status Validate() const;
};

// Points that land in the image: window index, pixel (x right, y down, pixel centres at
// integers) and camera-z depth.
struct ProjectedPoints {
  std::vector<uint32_t> index;
  std::vector<float> u;
  std::vector<float> v;
  std::vector<float> depth;

  size_t size() const { return index.size(); }
  bool empty() const { return index.empty(); }
};

// The frustum of the undistorted normalised coordinates (x/z, y/z) that covers the image plus
// the margin.
struct NormalizedBounds {
  float x_min = 0.0f;
  float x_max = 0.0f;
  float y_min = 0.0f;
  float y_max = 0.0f;
};
NormalizedBounds ImageBounds(const geometry::CameraModel& camera, double margin_px);

// Keeps a point when min_depth < z <= max_depth, it is inside the frustum bounds and its
// distorted pixel is inside the image (geometry::InImage). Reuses `out`'s buffers.
void ProjectPoints(const geometry::CameraModel& camera, const geometry::Pose& camera_from_map,
                   const PointCloudView& points, const ProjectionOptions& options,
                   ProjectedPoints* out);
ProjectedPoints ProjectPoints(const geometry::CameraModel& camera,
                              const geometry::Pose& camera_from_map, const PointCloudView& points,
                              const ProjectionOptions& options);

}  // namespace orchard::fusion
