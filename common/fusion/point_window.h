#pragma once

// Streaming accumulation of LiDAR scans in the map frame, deskewed per point time, kept for a
// time window around the images that need them.

#include <cstddef>
#include <deque>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/point_cloud.h"
#include "fusion/sensor_data.h"
#include "fusion/trajectory.h"
#include "geometry/pose.h"

namespace orchard::fusion {

struct PointWindowOptions {
  // The pose is interpolated once per step of point time (a group of columns), not per point.
  double deskew_step_s = 0.0005;

  absl::Status Validate() const;
};

class PointWindow {
 public:
  explicit PointWindow(PointWindowOptions options = {});

  // Transforms each point with map_from_body(t_point) * body_from_lidar and stores it.
  // Returns the stored points of this scan (valid until the next DropBefore).
  // Unavailable: the trajectory does not reach the end of the scan yet; add it again later.
  // OutOfRange: the scan starts before the trajectory, which will never cover it.
  absl::StatusOr<PointCloudView> AddScan(const LidarScan& scan, const Trajectory& trajectory,
                                         const geometry::Pose& body_from_lidar);

  // The stored points with times in [t_center_s - half_window_s, t_center_s + half_window_s];
  // their times are relative to t_center_s.
  PointCloud Gather(double t_center_s, double half_window_s = 0.75) const;
  void Gather(double t_center_s, double half_window_s, PointCloud* out) const;

  // Frees every scan whose points all lie before time_s.
  void DropBefore(double time_s);

  size_t size() const { return num_points_; }
  size_t num_scans() const { return blocks_.size(); }
  // Time of the latest stored point; 0 when empty.
  double latest_time_s() const;

 private:
  struct Block {
    double stamp_s = 0.0;
    float t_min = 0.0f;  // point times relative to stamp_s
    float t_max = 0.0f;
    PointCloud points;  // time_origin_s == stamp_s
  };

  PointWindowOptions options_;
  std::deque<Block> blocks_;
  size_t num_points_ = 0;
};

}  // namespace orchard::fusion
