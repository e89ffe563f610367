#pragma once

// The image footprint of a set of map-frame points seen from a camera, as a box-sized mask,
// and the IoU of two box-sized masks. No full-image buffers anywhere.

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "absl/status/status.h"
#include "absl/types/span.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"

namespace orchard::tracking {

// How the projected points become a mask.
//  - kConvexHull: the convex hull of the projected points, grown by `hull_grow_scale` of the
//    point spacing (in pixels at the median depth): the samples stop short of the silhouette by
//    up to a spacing. Best for fruit: a compact convex blob, stable when points are few.
//  - kSplats: a disc per point of radius `splat_scale` x spacing at the point's own depth.
//    Follows non-convex point sets (a partly occluded fruit), leaves holes when points are sparse.
// Synthetic spheres (tests): hull IoU with the true mask >= 0.87 from 15 to 1000 points; splats
// 0.66 (15 points) to 0.9 (1000 points).
enum class FootprintMode { kConvexHull, kSplats };

struct FootprintOptions {
  FootprintMode mode = FootprintMode::kConvexHull;
  // Point spacing on the surface, metres; 0: estimated from the projected points as
  // sqrt(hull area / points) at their median depth.
  double point_spacing_m = 0.0;
  // Radius in pixels = scale * fx * spacing / depth, clamped to [min, max] pixels.
  double hull_grow_scale = 0.25;
  double splat_scale = 0.75;
  double min_splat_radius_px = 0.5;
  double max_splat_radius_px = 25.0;
  // Points nearer than this along the optical axis are not projected.
  double min_depth_m = 0.05;
  // Points whose normalised coordinates lie beyond the image's field of view by this factor are
  // dropped (radial distortion folds far-off-axis points back into the image).
  double fov_margin = 1.25;

  absl::Status Validate() const;
};

struct ProjectedMask {
  cv::Rect box;  // clipped to the image; empty when nothing lands in the image
  cv::Mat mask;  // CV_8UC1, box.size(), 255 inside
  int area_px = 0;
  int points_used = 0;  // points in front of the camera and within the field of view

  bool empty() const { return area_px == 0; }
};

// The footprint of `points_map` in the camera at `map_from_camera`.
ProjectedMask ProjectFootprint(const geometry::CameraModel& camera,
                               const geometry::Pose& map_from_camera,
                               absl::Span<const Eigen::Vector3f> points_map,
                               const FootprintOptions& options = {});

// IoU of two masks given on their own boxes (each mask CV_8UC1 of its box's size; non-zero is
// inside). Only the overlap of the boxes is visited for the intersection. 0 when both are empty.
double MaskIoU(const cv::Rect& box_a, const cv::Mat& mask_a, const cv::Rect& box_b,
               const cv::Mat& mask_b);
// The same with the masks' non-zero pixel counts known.
double MaskIoU(const cv::Rect& box_a, const cv::Mat& mask_a, int area_a, const cv::Rect& box_b,
               const cv::Mat& mask_b, int area_b);

}  // namespace orchard::tracking
