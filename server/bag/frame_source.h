// Copyright 2024 Orchard4D authors.
//
// The streaming frame source: reads a session's ROS1 bags message by message
// (rosbag views over the needed topics through chunk_cached_view.h, never a
// whole bag in memory), decodes
// each sensor message into the plain types of fusion/sensor_data.h and hands
// them to a SensorSink in bag time order. This is the boundary where rosbag's
// exceptions become absl::Status values; nothing here throws.
//
// Topics come from the sensor profile, resolved as `orchard inspect` does
// (bag_assessment.h, over the session's bags taken together), so the
// inspector and the session job agree on what a bag must hold.

#ifndef ORCHARD_SERVER_BAG_FRAME_SOURCE_H_
#define ORCHARD_SERVER_BAG_FRAME_SOURCE_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "fusion/sensor_data.h"
#include "geometry/camera_model.h"
#include "geometry/pose.h"
#include "server/bag/sensor_profile.h"

namespace orchard::bag {

struct StreamOptions {
  // An image and a mask whose header stamps differ by at most this are one frame.
  double max_pair_gap_s = 0.02;
  // Within one topic, a header stamp more than this before the latest one is a
  // backwards clock jump: such messages are skipped (reason "clock jump")
  // until the stamps pass the latest delivered one again. A forward step of
  // more than this is reported as a warning (the messages are delivered).
  double clock_jump_s = 1.0;
  // True when the job's segmentation backend is "masks": the bags must have a
  // masks topic and images without a mask are skipped. When false, images
  // without a mask are delivered without labels (and counted).
  bool require_masks = false;
  // True when the job computes its poses from the LiDAR (odometry.source "lidar"): the bags
  // need no odometry topic, and one that is there is not read.
  bool poses_from_lidar = false;
  // Images waiting for their mask (or masks for their image) at most; older
  // ones are given up when more arrive.
  int max_pending_frames = 8;
  // Frames are held back until the first CameraInfo has been delivered, at
  // most this long (bag time), when the bags have a camera info topic.
  double camera_info_wait_s = 1.0;
  // Image stamp minus true exposure time (the calibration profile's
  // camera_time_offset_s); subtracted from CameraFrame::stamp_s. Pairing with
  // masks uses the stamps as recorded.
  double camera_time_offset_s = 0.0;
  // Warnings kept per kind (skip reason); the rest are only counted.
  int max_warnings_per_kind = 10;
  // rosbag readers of each bag, each holding one decompressed chunk
  // (chunk_cached_view.h): a bag written out of time order is otherwise
  // decompressed several times over.
  int bag_readers = 3;

  absl::Status Validate() const;
};

struct StreamStats {
  // Messages read, by topic (before decoding).
  std::map<std::string, uint64_t> messages_read;
  // Messages decoded and handed to the sink, by topic.
  std::map<std::string, uint64_t> decoded;
  // Messages or frames not delivered, by reason: "clock jump", "out of order",
  // "image without mask", "mask without image", "corrupt message",
  // "mask size mismatch", "invalid pose", "gps without fix", ...
  std::map<std::string, uint64_t> skipped;
  // For people: each names the topic and the (header) time; at most
  // StreamOptions::max_warnings_per_kind per kind. Includes the inspector's
  // warnings about the session's bags.
  std::vector<std::string> warnings;
  uint64_t warnings_dropped = 0;
  // Forward stamp steps larger than clock_jump_s (messages delivered).
  uint64_t forward_clock_jumps = 0;

  // Deliveries to the sink.
  uint64_t scans = 0;
  uint64_t points = 0;
  uint64_t frames = 0;
  uint64_t frames_with_labels = 0;
  uint64_t frames_without_labels = 0;  // delivered without (masks present, !require_masks)
  uint64_t poses = 0;
  uint64_t imu_samples = 0;
  uint64_t gps_fixes = 0;
  uint64_t camera_models = 0;
  uint64_t static_transforms = 0;
  // Serialized message bytes read from the bags (the streamed topics only).
  uint64_t message_bytes = 0;
  // Times a reader went to another chunk (ChunkCachedView::chunk_loads).
  uint64_t chunk_loads = 0;
  int bags = 0;

  uint64_t SkippedTotal() const;
};

// sensor_msgs/Imu, in the IMU's frame.
struct ImuSample {
  double stamp_s = 0.0;
  std::string frame_id;  // header.frame_id, without a leading '/'
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();     // rad/s
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();  // m/s^2, specific force
  // Absent when the message has none (orientation_covariance[0] == -1).
  std::optional<Eigen::Quaterniond> orientation;
};

// sensor_msgs/NavSatFix with a fix (messages without one are skipped).
struct GpsFix {
  double stamp_s = 0.0;
  std::string frame_id;  // the antenna's frame (header.frame_id)
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  // ENU, row major, m^2; covariance_type as NavSatFix (0 unknown ... 3 known).
  std::array<double, 9> position_covariance{};
  int covariance_type = 0;
  int status = 0;  // NavSatStatus: 0 fix, 1 SBAS, 2 GBAS
};

// What the session pipeline implements. A non-OK status from any method
// stops the stream and is returned by StreamSession.
class SensorSink {
 public:
  virtual ~SensorSink() = default;
  // The first CameraInfo, and again whenever the intrinsics change.
  virtual absl::Status OnCameraModel(const geometry::CameraModel& camera, double stamp_s) = 0;
  // Each transform of /tf_static once (again only when it changes). Frame
  // names without a leading '/'.
  virtual absl::Status OnStaticTransform(const std::string& parent, const std::string& child,
                                         const geometry::Pose& parent_from_child) = 0;
  virtual absl::Status OnPose(const fusion::PoseSample& pose) = 0;
  virtual absl::Status OnScan(fusion::LidarScan scan) = 0;
  // Frames in stamp order, index 0, 1, 2... across the session's bags.
  virtual absl::Status OnFrame(fusion::CameraFrame frame) = 0;
  virtual absl::Status OnGps(const GpsFix& fix) { return absl::OkStatus(); }
  virtual absl::Status OnImu(const ImuSample& imu) { return absl::OkStatus(); }
};

// Streams `bag_paths` (one session, in the given order; each bag in its time
// order) and calls `sink` in bag time order (frames may come slightly later
// than messages of other topics: they wait for their mask and the first
// CameraInfo). `stats` may be null; it is filled also when an error stops the
// stream. Errors:
//  - InvalidArgument: no bags, invalid profile or options; a message of the
//    wrong type on a topic; a message the decoders cannot read by design
//    (unsupported image encoding, big-endian or unusual point layout,
//    distortion model other than plumb_bob) naming topic, stamp and cause.
//  - FailedPrecondition: a required stream is missing (images, LiDAR points
//    or Ouster packets with their metadata, odometry, masks when
//    require_masks).
//  - NotFound / DataLoss / InvalidArgument from opening or reading a bag
//    (bag_error.h), naming the file.
// A damaged payload in one message (e.g. an image shorter than step * height,
// an undecodable JPEG) is skipped as "corrupt message" with a warning.
// Raw Ouster packets (ouster_ros/PacketMsg) become one scan per frame id in
// the sensor frame (fusion/ouster_packets.h), dated by the bag time of the
// frame's first packet; bad metadata is InvalidArgument naming the topic, a
// packet that does not decode is skipped as "corrupt message", and when none
// of them does (metadata of another sensor), the stream fails with
// FailedPrecondition naming the metadata topic and the first packet's error.
absl::Status StreamSession(const std::vector<std::string>& bag_paths, const SensorProfile& profile,
                           const StreamOptions& options, SensorSink& sink, StreamStats* stats);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_FRAME_SOURCE_H_
