// Copyright 2024 Orchard4D authors.
//
// Which topics the frame source reads for a session: the inspector's
// assessment (bag_assessment.h) of the session's bags taken together (their
// index summaries merged), so a split recording whose later bags lack the
// latched /tf_static or CameraInfo still resolves.

#ifndef ORCHARD_SERVER_BAG_SESSION_TOPICS_H_
#define ORCHARD_SERVER_BAG_SESSION_TOPICS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "server/bag/bag_summary.h"
#include "server/bag/sensor_profile.h"

namespace orchard::bag {

struct SessionTopics {
  // The topic read for each stream, "" when none.
  std::string points;
  // Raw Ouster packets and their sensor metadata, when the bags have no points.
  std::string lidar_packets;
  std::string lidar_metadata;
  std::string image;
  std::string camera_info;
  std::string odometry;
  std::string masks;
  std::string tf_static;
  std::string imu;
  std::string imu_packets;  // raw Ouster IMU packets, when there is no sensor_msgs/Imu topic
  std::string gps;
  std::vector<std::string> warnings;  // the assessment's
  std::vector<BagSummary> bags;       // per bag, in the given order

  std::vector<std::string> All() const;  // the non-empty ones, but the metadata
};

// The merged summary of several bags of one session: per topic, counts
// summed, first/last times over all bags, all datatypes.
BagSummary MergeSummaries(const std::vector<BagSummary>& bags);

// Errors: those of InspectBag; FailedPrecondition from CheckProcessable
// (missing images, LiDAR, odometry), or when `require_masks` and no masks
// topic is found; InvalidArgument when a bag starts more than `clock_jump_s`
// before the previous one ends (wrong order or overlapping bags).
// `poses_from_lidar`: no odometry topic is needed, and none is read.
absl::StatusOr<SessionTopics> ResolveSessionTopics(const std::vector<std::string>& bag_paths,
                                                   const SensorProfile& profile, bool require_masks,
                                                   double clock_jump_s,
                                                   bool poses_from_lidar = false);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_SESSION_TOPICS_H_
