#pragma once

// Plain sensor messages as the bag adapter (server/bag) hands them to the pipeline. Stamps are
// seconds (bag header stamps, double). No ROS types here.

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "geometry/geodetic.h"
#include "geometry/pose.h"

namespace orchard::fusion {

// One LiDAR scan in the lidar frame, invalid returns (zero xyz / zero range) removed.
struct LidarScan {
  double stamp_s = 0.0;                 // scan start (ouster-ros header stamp)
  std::vector<Eigen::Vector3f> points;  // lidar frame
  std::vector<float> time_offset_s;     // per point, seconds after stamp_s; empty: all at stamp_s
};

// One camera image, with the supplied instance masks when the bag has them.
struct CameraFrame {
  int64_t index = 0;              // 0-based frame number in the session, time order
  double stamp_s = 0.0;           // exposure middle (time offset already applied)
  cv::Mat bgr;                    // CV_8UC3
  std::optional<cv::Mat> labels;  // CV_16UC1 label image (0 background), same size
};

// One GNSS fix of the antenna.
struct GpsSample {
  double stamp_s = 0.0;
  geometry::Geodetic fix;
  Eigen::Vector3d antenna_in_body = Eigen::Vector3d::Zero();  // the lever arm
};

// One odometry pose: map (session odometry frame) from body.
struct PoseSample {
  double stamp_s = 0.0;
  geometry::Pose map_from_body = geometry::Pose::Identity();
};

}  // namespace orchard::fusion
