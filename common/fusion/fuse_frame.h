#pragma once

// One image's fruit observations: the window points that project inside each instance mask,
// depth-gated to the nearest surface.

#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/observation.h"
#include "fusion/point_cloud.h"
#include "fusion/projection.h"
#include "geometry/camera_model.h"
#include "segmentation/instance.h"

namespace orchard::fusion {

struct FusionOptions {
  double window_s = 1.5;  // LiDAR window around the image time, total
  double min_depth_m = 0.3;
  double max_depth_m = 8.0;

  // Robust depth gating (ours): keep the nearest depth cluster of the mask's points. Clusters
  // are split at gaps larger than depth_gap_m; the nearest one with at least
  // min_cluster_points points is kept, up to max_cluster_depth_m behind its nearest point.
  // Off: every point in the mask.
  bool depth_gating = true;
  double depth_gap_m = 0.04;
  int min_cluster_points = 3;
  double max_cluster_depth_m = 0.12;
  // (ours) With few points in the mask (a small fruit), a cluster of at least this share of
  // them also qualifies: min(min_cluster_points, max(1, ceil(share x points))). 0: off.
  double min_cluster_fraction = 0.0;

  // Optional occlusion test before gating: the mask's points are binned in cells of
  // occlusion_cell_px pixels and a point farther than occlusion_tolerance_m behind the nearest
  // point of its cell (or of the 8 neighbouring cells) is dropped.
  bool occlusion_test = false;
  int occlusion_cell_px = 4;
  double occlusion_tolerance_m = 0.08;

  absl::Status Validate() const;
  ProjectionOptions projection() const;
};

// The indices (into `depths`) kept by the depth gating, ascending by depth. When no cluster has
// min_cluster_points points, the largest one (the nearest of equals) is kept.
// The points a cluster needs to be kept for a mask holding `mask_points` (see above).
size_t RequiredClusterPoints(size_t mask_points, const FusionOptions& options);

std::vector<int> NearestDepthCluster(const std::vector<float>& depths,
                                     const FusionOptions& options);

// `projected` is `points` projected with camera_from_map = view.map_from_camera^-1 (see
// ProjectPoints). A point whose pixel lies in several masks is given to each of them; each
// instance's gating then keeps it only when it is on that instance's nearest surface. An
// instance without points gives an Observation without points, never a drop. Observation::mask
// shares the instance's pixels (cv::Mat reference).
absl::StatusOr<std::vector<Observation>> FuseFrame(
    const geometry::CameraModel& camera, const CameraView& view, const ProjectedPoints& projected,
    const PointCloudView& points, const std::vector<segmentation::Instance>& instances,
    const FusionOptions& options);

// Projects `points` into the view, then fuses.
absl::StatusOr<std::vector<Observation>> FuseFrame(
    const geometry::CameraModel& camera, const CameraView& view, const PointCloudView& points,
    const std::vector<segmentation::Instance>& instances, const FusionOptions& options);

}  // namespace orchard::fusion
