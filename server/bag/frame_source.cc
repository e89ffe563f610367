// Copyright 2024 Orchard4D authors.

#include "server/bag/frame_source.h"

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/NavSatFix.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>

#include <cmath>
#include <deque>
#include <map>
#include <memory>
#include <optional>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "fusion/ouster_packets.h"
#include "server/bag/bag_error.h"
#include "server/bag/bag_file.h"
#include "server/bag/calibration_messages.h"
#include "server/bag/chunk_cached_view.h"
#include "server/bag/frame_pairing.h"
#include "server/bag/image_decoder.h"
#include "server/bag/navigation_messages.h"
#include "server/bag/ouster_messages.h"
#include "server/bag/pipeline_input.h"
#include "server/bag/point_cloud_decoder.h"
#include "server/bag/session_topics.h"
#include "server/bag/stamp_order.h"

namespace orchard::bag {

absl::Status StreamOptions::Validate() const {
  if (!(max_pair_gap_s >= 0.0) || !std::isfinite(max_pair_gap_s)) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_pair_gap_s must be finite and >= 0, got ", max_pair_gap_s));
  }
  if (!(clock_jump_s > 0.0) || !std::isfinite(clock_jump_s)) {
    return absl::InvalidArgumentError(
        absl::StrCat("clock_jump_s must be finite and > 0, got ", clock_jump_s));
  }
  if (max_pending_frames < 1) {
    return absl::InvalidArgumentError(
        absl::StrCat("max_pending_frames must be >= 1, got ", max_pending_frames));
  }
  if (!(camera_info_wait_s >= 0.0) || !std::isfinite(camera_info_wait_s)) {
    return absl::InvalidArgumentError(
        absl::StrCat("camera_info_wait_s must be finite and >= 0, got ", camera_info_wait_s));
  }
  if (!std::isfinite(camera_time_offset_s)) {
    return absl::InvalidArgumentError("camera_time_offset_s must be finite");
  }
  if (bag_readers < 1 || bag_readers > 16) {
    return absl::InvalidArgumentError(
        absl::StrCat("bag_readers must be in [1, 16], got ", bag_readers));
  }
  if (max_warnings_per_kind < 0) {
    return absl::InvalidArgumentError("max_warnings_per_kind must be >= 0");
  }
  return absl::OkStatus();
}

uint64_t StreamStats::SkippedTotal() const {
  uint64_t total = 0;
  for (const auto& [reason, count] : skipped) total += count;
  return total;
}

namespace {

std::string At(const std::string& topic, double stamp_s) {
  return absl::StrFormat("%s at %.6f", topic, stamp_s);
}

bool SameCamera(const geometry::CameraModel& a, const geometry::CameraModel& b) {
  return a.width == b.width && a.height == b.height && a.fx == b.fx && a.fy == b.fy &&
         a.cx == b.cx && a.cy == b.cy && a.k1 == b.k1 && a.k2 == b.k2 && a.p1 == b.p1 &&
         a.p2 == b.p2;
}

// Reads the session's bags and drives the sink; one per StreamSession call.
class SessionStreamer {
 public:
  SessionStreamer(SessionTopics topics, const SensorProfile& profile, const StreamOptions& options,
                  SensorSink& sink, StreamStats& stats)
      : topics_(std::move(topics)),
        profile_(profile),
        options_(options),
        sink_(sink),
        stats_(stats),
        pairer_(options.max_pair_gap_s, !topics_.masks.empty(), options.max_pending_frames) {
    for (const std::string& warning : topics_.warnings) Warn("inspection", warning);
  }

  absl::Status StreamBag(const std::string& path) {
    absl::StatusOr<std::unique_ptr<BagFile>> file = BagFile::Open(path);
    if (!file.ok()) return file.status();
    ++stats_.bags;
    path_ = path;
    const std::vector<std::string> topics = topics_.All();
    absl::Status user_error;  // a decode or sink error, not an exception
    absl::Status read = RunGuarded(path, [&] {
      ChunkCachedView view(**file, topics, options_.bag_readers);
      view.ForEach([&](const rosbag::MessageInstance& message) {
        user_error = Handle(message);
        return user_error.ok();
      });
      stats_.chunk_loads += static_cast<uint64_t>(view.chunk_loads());
      return absl::OkStatus();
    });
    if (!user_error.ok()) return user_error;
    return read;
  }

  // The sensor metadata of raw Ouster packets: the first message on its topic, in the first bag
  // that has one.
  absl::Status LoadOusterMetadata(const std::vector<std::string>& paths) {
    const std::string& topic = topics_.lidar_metadata;
    for (const std::string& path : paths) {
      absl::StatusOr<std::unique_ptr<BagFile>> file = BagFile::Open(path);
      if (!file.ok()) return file.status();
      path_ = path;
      std::optional<std::string> json;
      double stamp = 0.0;
      absl::Status user_error;
      absl::Status read = RunGuarded(path, [&] {
        rosbag::View view((*file)->bag(), rosbag::TopicQuery(topic));
        for (const rosbag::MessageInstance& message : view) {
          if (message.getDataType() != "std_msgs/String") {
            user_error = WrongType(message, PipelineInput::kLidarMetadata);
            break;
          }
          auto text = Instantiate<std_msgs::String>(message);
          if (!text.ok()) {
            user_error = text.status();
            break;
          }
          json = (*text)->data;
          stamp = message.getTime().toSec();
          break;
        }
        return absl::OkStatus();
      });
      if (!user_error.ok()) return user_error;
      if (!read.ok()) return read;
      if (!json) continue;
      absl::StatusOr<fusion::OusterSensorInfo> info = fusion::ParseOusterMetadata(*json);
      if (!info.ok()) {
        return absl::InvalidArgumentError(
            absl::StrCat(At(topic, stamp), " (", path, "): ", info.status().message()));
      }
      imu_to_sensor_ = info->imu_to_sensor_mm.topLeftCorner<3, 3>();
      imu_profile_ = info->imu_profile;
      ouster_.emplace(*std::move(info));
      return absl::OkStatus();
    }
    return absl::FailedPreconditionError(
        absl::StrCat("no message on the Ouster metadata topic ", topic, ": the lidar packets on ",
                     topics_.lidar_packets, " cannot be turned into points without it"));
  }

  absl::Status Finish() {
    if (ouster_) {
      if (std::optional<fusion::LidarScan> last = ouster_->Flush()) {
        if (absl::Status sent = DeliverScan(*std::move(last), topics_.lidar_packets); !sent.ok()) {
          return sent;
        }
      }
      if (stats_.scans == 0 && packets_failed_ > 0) {
        return absl::FailedPreconditionError(absl::StrCat(
            "none of the ", packets_failed_, " lidar packets decodes with the Ouster metadata on ",
            topics_.lidar_metadata,
            " (metadata of another sensor or lidar mode?); the first: ", first_packet_error_));
      }
    }
    pairer_.Finish();
    finishing_ = true;
    return DrainFrames(INFINITY);
  }

 private:
  void Warn(const std::string& kind, std::string text) {
    int& count = warnings_by_kind_[kind];
    if (count >= options_.max_warnings_per_kind) {
      ++stats_.warnings_dropped;
      return;
    }
    ++count;
    stats_.warnings.push_back(std::move(text));
  }

  void Skip(const std::string& reason, const std::string& topic, double stamp_s,
            const std::string& detail = "") {
    ++stats_.skipped[reason];
    Warn(reason, absl::StrCat(At(topic, stamp_s), ": skipped (", reason, detail.empty() ? "" : ": ",
                              detail, ")"));
  }

  // The header stamp, or the bag time when the header has none.
  double StampOf(const std::string& topic, const ros::Time& header, const ros::Time& record) {
    if (!header.isZero()) return header.toSec();
    Warn(absl::StrCat("zero stamp ", topic),
         absl::StrCat(At(topic, record.toSec()), ": header stamp is 0; using the bag time"));
    return record.toSec();
  }

  // Whether a message with this stamp may be delivered; counts it if not.
  bool CheckStamp(const std::string& topic, double stamp_s) {
    auto it = clocks_.find(topic);
    if (it == clocks_.end()) it = clocks_.emplace(topic, StampOrder(options_.clock_jump_s)).first;
    const double latest = it->second.latest();
    switch (it->second.Check(stamp_s)) {
      case StampVerdict::kFirst:
      case StampVerdict::kForward:
        return true;
      case StampVerdict::kForwardJump:
        ++stats_.forward_clock_jumps;
        Warn("forward clock jump", absl::StrFormat("%s: stamps jump %.3f s forward (from %.6f)",
                                                   At(topic, stamp_s), stamp_s - latest, latest));
        return true;
      case StampVerdict::kDuplicate:
        Skip("duplicate stamp", topic, stamp_s);
        return false;
      case StampVerdict::kOutOfOrder:
        Skip("out of order", topic, stamp_s,
             absl::StrFormat("%.6f s before the previous message", latest - stamp_s));
        return false;
      case StampVerdict::kClockJump:
        Skip("clock jump", topic, stamp_s,
             absl::StrFormat("%.3f s before the latest stamp %.6f", latest - stamp_s, latest));
        return false;
    }
    return false;
  }

  // A decoder's error: DataLoss skips the message, anything else stops.
  absl::Status DecodeFailure(const absl::Status& status, const std::string& topic, double stamp_s) {
    if (absl::IsDataLoss(status)) {
      Skip("corrupt message", topic, stamp_s, std::string(status.message()));
      return absl::OkStatus();
    }
    return absl::Status(status.code(), absl::StrCat(At(topic, stamp_s), ": ", status.message()));
  }

  template <typename T>
  absl::StatusOr<boost::shared_ptr<T>> Instantiate(const rosbag::MessageInstance& message) {
    boost::shared_ptr<T> out;
    try {
      out = message.instantiate<T>();
    } catch (...) {
      // A payload that does not deserialize: say which message it was.
      const absl::Status status = CurrentExceptionToStatus(path_);
      return absl::Status(
          status.code(),
          absl::StrCat(status.message(), " (", At(message.getTopic(), message.getTime().toSec()),
                       ", ", message.getDataType(), ")"));
    }
    if (out == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat(
          At(message.getTopic(), message.getTime().toSec()), ": cannot read ",
          message.getDataType(), " (md5 ", message.getMD5Sum(), ") as ",
          ros::message_traits::DataType<T>::value(), " (another message definition?)"));
    }
    return out;
  }

  absl::Status WrongType(const rosbag::MessageInstance& message, PipelineInput input) {
    return absl::InvalidArgumentError(
        absl::StrCat(At(message.getTopic(), message.getTime().toSec()), ": message of type ",
                     message.getDataType(), " on the ", SpecFor(input).description,
                     " topic, expected ", SpecFor(input).AcceptedTypesText()));
  }

  absl::Status Handle(const rosbag::MessageInstance& message) {
    const std::string& topic = message.getTopic();
    ++stats_.messages_read[topic];
    stats_.message_bytes += message.size();
    const std::string& type = message.getDataType();
    // Profile validation keeps topics distinct, so the first match is the one.
    if (topic == topics_.points) {
      if (type != "sensor_msgs/PointCloud2") return WrongType(message, PipelineInput::kLidarPoints);
      return HandleScan(message);
    }
    if (topic == topics_.lidar_packets) {
      if (type != "ouster_ros/PacketMsg") return WrongType(message, PipelineInput::kLidarPackets);
      return HandlePacket(message);
    }
    if (topic == topics_.image) {
      if (type == "sensor_msgs/Image") return HandleImage<sensor_msgs::Image>(message, false);
      if (type == "sensor_msgs/CompressedImage") {
        return HandleImage<sensor_msgs::CompressedImage>(message, false);
      }
      return WrongType(message, PipelineInput::kImage);
    }
    if (topic == topics_.masks) {
      if (type == "sensor_msgs/Image") return HandleImage<sensor_msgs::Image>(message, true);
      if (type == "sensor_msgs/CompressedImage") {
        return HandleImage<sensor_msgs::CompressedImage>(message, true);
      }
      return WrongType(message, PipelineInput::kMasks);
    }
    if (topic == topics_.camera_info) {
      if (type != "sensor_msgs/CameraInfo") return WrongType(message, PipelineInput::kCameraInfo);
      return HandleCameraInfo(message);
    }
    if (topic == topics_.odometry) {
      if (type != "nav_msgs/Odometry") return WrongType(message, PipelineInput::kOdometry);
      return HandleOdometry(message);
    }
    if (topic == topics_.tf_static) {
      if (type != "tf2_msgs/TFMessage") return WrongType(message, PipelineInput::kTfStatic);
      return HandleTfStatic(message);
    }
    if (topic == topics_.imu) {
      if (type != "sensor_msgs/Imu") return WrongType(message, PipelineInput::kImu);
      return HandleImu(message);
    }
    if (topic == topics_.imu_packets) {
      if (type != "ouster_ros/PacketMsg") return WrongType(message, PipelineInput::kImuPackets);
      return HandleImuPacket(message);
    }
    if (topic == topics_.gps) {
      if (type != "sensor_msgs/NavSatFix") return WrongType(message, PipelineInput::kGps);
      return HandleGps(message);
    }
    return absl::OkStatus();
  }

  absl::Status HandleScan(const rosbag::MessageInstance& message) {
    auto cloud = Instantiate<sensor_msgs::PointCloud2>(message);
    if (!cloud.ok()) return cloud.status();
    const std::string& topic = message.getTopic();
    const double stamp = StampOf(topic, (*cloud)->header.stamp, message.getTime());
    AdvanceTime(stamp);
    if (!CheckStamp(topic, stamp)) return DrainFrames(now_s_);
    absl::StatusOr<fusion::LidarScan> scan = DecodePointCloud(**cloud);
    if (!scan.ok()) return DecodeFailure(scan.status(), topic, stamp);
    scan->stamp_s = stamp;
    ++stats_.decoded[topic];
    return SendScan(*std::move(scan));
  }

  // Packets carry no header: the bag time of the first packet of a frame dates its scan. A packet
  // that does not decode (size or measurement id) is skipped.
  absl::Status HandlePacket(const rosbag::MessageInstance& message) {
    auto packet = Instantiate<ouster_ros::PacketMsg>(message);
    if (!packet.ok()) return packet.status();
    const std::string& topic = message.getTopic();
    const double stamp = message.getTime().toSec();
    absl::StatusOr<std::optional<fusion::LidarScan>> done =
        ouster_->Add((*packet)->buf.data(), (*packet)->buf.size(), stamp);
    if (!done.ok()) {
      if (packets_failed_++ == 0)
        first_packet_error_ = At(topic, stamp) + ": " + std::string(done.status().message());
      Skip("corrupt message", topic, stamp, std::string(done.status().message()));
      return absl::OkStatus();
    }
    ++stats_.decoded[topic];
    if (!done->has_value()) return absl::OkStatus();
    return DeliverScan(**std::move(done), topic);
  }

  absl::Status DeliverScan(fusion::LidarScan scan, const std::string& topic) {
    const double stamp = scan.stamp_s;
    AdvanceTime(stamp);
    if (!CheckStamp(topic, stamp)) return DrainFrames(now_s_);
    return SendScan(std::move(scan));
  }

  // A scan whose stamp passed CheckStamp, to the sink.
  absl::Status SendScan(fusion::LidarScan scan) {
    ++stats_.scans;
    stats_.points += scan.points.size();
    if (absl::Status sent = sink_.OnScan(std::move(scan)); !sent.ok()) return sent;
    return DrainFrames(now_s_);
  }

  absl::Status HandleOdometry(const rosbag::MessageInstance& message) {
    auto odometry = Instantiate<nav_msgs::Odometry>(message);
    if (!odometry.ok()) return odometry.status();
    const std::string& topic = message.getTopic();
    const double stamp = StampOf(topic, (*odometry)->header.stamp, message.getTime());
    AdvanceTime(stamp);
    if (!CheckStamp(topic, stamp)) return DrainFrames(now_s_);
    absl::StatusOr<fusion::PoseSample> pose = PoseFromOdometry(**odometry);
    if (!pose.ok()) {
      Skip("invalid pose", topic, stamp, std::string(pose.status().message()));
      return DrainFrames(now_s_);
    }
    pose->stamp_s = stamp;
    ++stats_.decoded[topic];
    ++stats_.poses;
    if (absl::Status sent = sink_.OnPose(*pose); !sent.ok()) return sent;
    return DrainFrames(now_s_);
  }

  absl::Status HandleImu(const rosbag::MessageInstance& message) {
    auto imu = Instantiate<sensor_msgs::Imu>(message);
    if (!imu.ok()) return imu.status();
    const std::string& topic = message.getTopic();
    const double stamp = StampOf(topic, (*imu)->header.stamp, message.getTime());
    if (!CheckStamp(topic, stamp)) return absl::OkStatus();
    absl::StatusOr<ImuSample> sample = ImuFromMessage(**imu);
    if (!sample.ok()) {
      Skip("invalid IMU sample", topic, stamp, std::string(sample.status().message()));
      return absl::OkStatus();
    }
    sample->stamp_s = stamp;
    ++stats_.decoded[topic];
    ++stats_.imu_samples;
    return sink_.OnImu(*sample);
  }

  // Raw Ouster IMU packets (LEGACY profile), dated by their bag time as the lidar packets are,
  // turned into the sensor frame with the metadata's imu_to_sensor_transform.
  absl::Status HandleImuPacket(const rosbag::MessageInstance& message) {
    auto packet = Instantiate<ouster_ros::PacketMsg>(message);
    if (!packet.ok()) return packet.status();
    const std::string& topic = message.getTopic();
    const double stamp = message.getTime().toSec();
    if (imu_profile_ != "LEGACY") {
      Skip("IMU profile not decoded", topic, stamp,
           absl::StrCat("udp_profile_imu ", imu_profile_, " (only LEGACY is decoded)"));
      return absl::OkStatus();
    }
    if (!CheckStamp(topic, stamp)) return absl::OkStatus();
    absl::StatusOr<fusion::OusterImuPacket> decoded =
        fusion::DecodeOusterImuPacket((*packet)->buf.data(), (*packet)->buf.size());
    if (!decoded.ok()) {
      Skip("corrupt message", topic, stamp, std::string(decoded.status().message()));
      return absl::OkStatus();
    }
    ImuSample sample;
    sample.stamp_s = stamp;
    sample.frame_id = "os_sensor";
    sample.angular_velocity = imu_to_sensor_ * decoded->angular_velocity_rps;
    sample.linear_acceleration = imu_to_sensor_ * decoded->acceleration_mps2;
    ++stats_.decoded[topic];
    ++stats_.imu_samples;
    return sink_.OnImu(sample);
  }

  absl::Status HandleGps(const rosbag::MessageInstance& message) {
    auto fix = Instantiate<sensor_msgs::NavSatFix>(message);
    if (!fix.ok()) return fix.status();
    const std::string& topic = message.getTopic();
    const double stamp = StampOf(topic, (*fix)->header.stamp, message.getTime());
    if (!CheckStamp(topic, stamp)) return absl::OkStatus();
    absl::StatusOr<GpsFix> gps = GpsFromMessage(**fix);
    if (!gps.ok()) {
      Skip("gps without fix", topic, stamp, std::string(gps.status().message()));
      return absl::OkStatus();
    }
    gps->stamp_s = stamp;
    ++stats_.decoded[topic];
    ++stats_.gps_fixes;
    return sink_.OnGps(*gps);
  }

  absl::Status HandleTfStatic(const rosbag::MessageInstance& message) {
    auto tf = Instantiate<tf2_msgs::TFMessage>(message);
    if (!tf.ok()) return tf.status();
    const std::string& topic = message.getTopic();
    absl::StatusOr<std::vector<StaticTransform>> transforms = StaticTransformsFromTf(**tf);
    if (!transforms.ok()) {
      return DecodeFailure(transforms.status(), topic, message.getTime().toSec());
    }
    ++stats_.decoded[topic];
    for (const StaticTransform& transform : *transforms) {
      const auto key = std::make_pair(transform.parent, transform.child);
      auto it = static_transforms_.find(key);
      if (it != static_transforms_.end() &&
          it->second.isApprox(transform.parent_from_child, 1e-12)) {
        continue;  // repeated (latched /tf_static in each split bag)
      }
      static_transforms_[key] = transform.parent_from_child;
      ++stats_.static_transforms;
      if (absl::Status sent = sink_.OnStaticTransform(transform.parent, transform.child,
                                                      transform.parent_from_child);
          !sent.ok()) {
        return sent;
      }
    }
    return absl::OkStatus();
  }

  absl::Status HandleCameraInfo(const rosbag::MessageInstance& message) {
    auto info = Instantiate<sensor_msgs::CameraInfo>(message);
    if (!info.ok()) return info.status();
    const std::string& topic = message.getTopic();
    const double stamp = StampOf(topic, (*info)->header.stamp, message.getTime());
    absl::StatusOr<geometry::CameraModel> camera = CameraModelFromInfo(**info);
    if (!camera.ok()) {
      if (profile_.camera_intrinsics_provided) {
        // The calibration profile's intrinsics are used; nothing is lost.
        ++stats_.skipped["unusable camera info"];
        Warn("unusable camera info",
             absl::StrCat(At(topic, stamp), ": ", camera.status().message(),
                          " (ignored: the calibration profile gives the intrinsics)"));
        return absl::OkStatus();
      }
      return absl::Status(camera.status().code(),
                          absl::StrCat(At(topic, stamp), ": ", camera.status().message()));
    }
    ++stats_.decoded[topic];
    if (camera_ && SameCamera(*camera_, *camera)) return DrainFrames(now_s_);
    if (camera_) {
      Warn("camera change", absl::StrCat(At(topic, stamp), ": the camera intrinsics change"));
    }
    camera_ = *camera;
    ++stats_.camera_models;
    if (absl::Status sent = sink_.OnCameraModel(*camera_, stamp); !sent.ok()) return sent;
    return DrainFrames(now_s_);
  }

  template <typename Msg>
  absl::Status HandleImage(const rosbag::MessageInstance& message, bool mask) {
    auto image = Instantiate<Msg>(message);
    if (!image.ok()) return image.status();
    const std::string& topic = message.getTopic();
    const double stamp = StampOf(topic, (*image)->header.stamp, message.getTime());
    AdvanceTime(stamp);
    if (!CheckStamp(topic, stamp)) return DrainFrames(now_s_);
    boost::shared_ptr<Msg> held = *std::move(image);
    PendingPayload payload;
    payload.stamp_s = stamp;
    if constexpr (std::is_same_v<Msg, sensor_msgs::Image>) {
      payload.decode = mask ? LazyMat([held] { return DecodeMask(*held); })
                            : LazyMat([held] { return DecodeImage(*held); });
    } else {
      payload.decode = mask ? LazyMat([held] { return DecodeCompressedMask(*held); })
                            : LazyMat([held] { return DecodeCompressedImage(*held); });
    }
    if (mask) {
      pairer_.AddMask(std::move(payload));
    } else {
      pairer_.AddImage(std::move(payload));
    }
    return DrainFrames(now_s_);
  }

  void AdvanceTime(double stamp_s) { now_s_ = std::max(now_s_, stamp_s); }

  // Moves paired frames out of the pairer and delivers those not waiting for
  // the first CameraInfo any more.
  absl::Status DrainFrames(double now_s) {
    for (double stamp : pairer_.TakeUnmatchedMasks()) {
      Skip("mask without image", topics_.masks, stamp);
    }
    while (!pairer_.ready().empty()) {
      ready_.push_back(std::move(pairer_.ready().front()));
      pairer_.ready().pop_front();
    }
    while (!ready_.empty()) {
      const bool camera_known =
          camera_.has_value() || topics_.camera_info.empty() || profile_.camera_intrinsics_provided;
      if (!camera_known && !finishing_ &&
          now_s - ready_.front().image.stamp_s <= options_.camera_info_wait_s) {
        return absl::OkStatus();
      }
      if (!camera_known && !warned_no_camera_) {
        warned_no_camera_ = true;
        Warn("no camera info",
             absl::StrCat(At(topics_.image, ready_.front().image.stamp_s), ": no CameraInfo on ",
                          topics_.camera_info, " yet; frames are delivered without it"));
      }
      FramePair pair = std::move(ready_.front());
      ready_.pop_front();
      if (absl::Status delivered = DeliverFrame(std::move(pair)); !delivered.ok()) {
        return delivered;
      }
    }
    return absl::OkStatus();
  }

  absl::Status DeliverFrame(FramePair pair) {
    const std::string& topic = topics_.image;
    const double stamp = pair.image.stamp_s;
    if (!topics_.masks.empty() && !pair.mask && options_.require_masks) {
      Skip("image without mask", topic, stamp);
      return absl::OkStatus();
    }
    absl::StatusOr<cv::Mat> bgr = pair.image.decode();
    if (!bgr.ok()) return DecodeFailure(bgr.status(), topic, stamp);
    fusion::CameraFrame frame;
    if (pair.mask) {
      absl::StatusOr<cv::Mat> labels = pair.mask->decode();
      if (!labels.ok()) {
        if (!absl::IsDataLoss(labels.status())) {
          return DecodeFailure(labels.status(), topics_.masks, pair.mask->stamp_s);
        }
        Skip("corrupt mask", topics_.masks, pair.mask->stamp_s,
             std::string(labels.status().message()));
        if (options_.require_masks) return absl::OkStatus();
      } else if (labels->size() != bgr->size()) {
        Skip("mask size mismatch", topics_.masks, pair.mask->stamp_s,
             absl::StrCat("mask ", labels->cols, "x", labels->rows, ", image ", bgr->cols, "x",
                          bgr->rows));
        if (options_.require_masks) return absl::OkStatus();
      } else {
        frame.labels = *std::move(labels);
        ++stats_.decoded[topics_.masks];
      }
    }
    if (!topics_.masks.empty() && !frame.labels) {
      ++stats_.frames_without_labels;
      Warn("image without mask",
           absl::StrCat(At(topic, stamp), ": no mask; delivered without labels"));
    }
    if (camera_ && !warned_size_ && (bgr->cols != camera_->width || bgr->rows != camera_->height)) {
      warned_size_ = true;
      Warn("image size",
           absl::StrCat(At(topic, stamp), ": image is ", bgr->cols, "x", bgr->rows,
                        ", the CameraInfo says ", camera_->width, "x", camera_->height));
    }
    frame.index = next_index_++;
    frame.stamp_s = stamp - options_.camera_time_offset_s;
    frame.bgr = *std::move(bgr);
    ++stats_.decoded[topic];
    ++stats_.frames;
    if (frame.labels) ++stats_.frames_with_labels;
    return sink_.OnFrame(std::move(frame));
  }

  const SessionTopics topics_;
  std::string path_;  // the bag being read
  const SensorProfile& profile_;
  const StreamOptions& options_;
  SensorSink& sink_;
  StreamStats& stats_;
  FramePairer pairer_;
  std::deque<FramePair> ready_;
  std::map<std::string, StampOrder> clocks_;
  std::map<std::pair<std::string, std::string>, geometry::Pose> static_transforms_;
  std::map<std::string, int> warnings_by_kind_;
  std::optional<geometry::CameraModel> camera_;
  std::optional<fusion::OusterScanBuilder> ouster_;
  // From the Ouster metadata when the bags have it (identity and LEGACY otherwise).
  Eigen::Matrix3d imu_to_sensor_ = Eigen::Matrix3d::Identity();
  std::string imu_profile_ = "LEGACY";
  uint64_t packets_failed_ = 0;
  std::string first_packet_error_;
  double now_s_ = -INFINITY;
  int64_t next_index_ = 0;
  bool finishing_ = false;
  bool warned_no_camera_ = false;
  bool warned_size_ = false;
};

}  // namespace

absl::Status StreamSession(const std::vector<std::string>& bag_paths, const SensorProfile& profile,
                           const StreamOptions& options, SensorSink& sink, StreamStats* stats) {
  StreamStats local;
  StreamStats& out = stats != nullptr ? *stats : local;
  out = StreamStats();
  if (bag_paths.empty()) return absl::InvalidArgumentError("no bags to stream");
  if (absl::Status valid = profile.Validate(); !valid.ok()) return valid;
  if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
  absl::StatusOr<SessionTopics> topics = ResolveSessionTopics(
      bag_paths, profile, options.require_masks, options.clock_jump_s, options.poses_from_lidar);
  if (!topics.ok()) return topics.status();
  const bool packets = !topics->lidar_packets.empty();
  SessionStreamer streamer(*std::move(topics), profile, options, sink, out);
  if (packets) {
    if (absl::Status loaded = streamer.LoadOusterMetadata(bag_paths); !loaded.ok()) return loaded;
  }
  for (const std::string& path : bag_paths) {
    if (absl::Status streamed = streamer.StreamBag(path); !streamed.ok()) return streamed;
  }
  return streamer.Finish();
}

}  // namespace orchard::bag
