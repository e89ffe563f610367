#pragma once

// Adapter from the bag frame source to the session localizer: decoded messages in, the rig
// (intrinsics from CameraInfo, extrinsics from /tf_static, else the configured calibration)
// resolved before the first frame.

#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "geometry/rig_calibration.h"
#include "localize/localizer.h"
#include "server/bag/frame_source.h"

namespace orchard::jobs {

struct RigFrames {
  std::string body = "body";
  std::string camera = "camera";
  std::string lidar = "os_sensor";
};

class LocalizeSink : public bag::SensorSink {
 public:
  // `fallback`: a calibration file's rig, used for what the bags do not carry.
  // `on_frame`: called after each delivered frame (progress, cancellation); its error stops.
  LocalizeSink(localize::SessionLocalizer* localizer,
               std::optional<geometry::RigCalibration> fallback,
               std::function<absl::Status(double stamp_s)> on_frame, RigFrames frames = {});

  // Called after each delivered scan (its error stops): a stretch of the bag without images
  // still reaches checkpoints.
  void set_on_scan(std::function<absl::Status(double stamp_s)> on_scan) {
    on_scan_ = std::move(on_scan);
  }

  absl::Status OnCameraModel(const geometry::CameraModel& camera, double stamp_s) override;
  absl::Status OnStaticTransform(const std::string& parent, const std::string& child,
                                 const geometry::Pose& parent_from_child) override;
  absl::Status OnPose(const fusion::PoseSample& pose) override;
  absl::Status OnScan(fusion::LidarScan scan) override;
  absl::Status OnGps(const bag::GpsFix& fix) override;
  // The gyro, turned into the body frame (the IMU frame from /tf_static, else the LiDAR's).
  absl::Status OnImu(const bag::ImuSample& imu) override;
  absl::Status OnFrame(fusion::CameraFrame frame) override;

  // After the stream: frames still waiting for the rig are given to the localizer, or the reason
  // the rig could not be resolved is returned.
  absl::Status Flush();

  const std::vector<std::string>& warnings() const { return warnings_; }
  // Where the rig came from ("bag" / "calibration file" per part), once resolved.
  const std::string& rig_source() const { return rig_source_; }
  // The LiDAR-camera extrinsic as the bag or calibration file states it (before any
  // rig.camera_turn), once resolved.
  const std::optional<geometry::Pose>& stated_body_from_camera() const {
    return stated_body_from_camera_;
  }

 private:
  absl::Status ResolveRig(double stamp_s);
  std::optional<geometry::Pose> Lookup(const std::string& from, const std::string& to) const;

  localize::SessionLocalizer* localizer_;
  std::optional<geometry::RigCalibration> fallback_;
  std::function<absl::Status(double)> on_frame_;
  std::function<absl::Status(double)> on_scan_;
  RigFrames frames_;
  std::optional<geometry::CameraModel> camera_;
  std::map<std::pair<std::string, std::string>, geometry::Pose> transforms_;  // parent_from_child
  bool rig_set_ = false;
  std::string rig_source_;
  std::optional<geometry::Pose> stated_body_from_camera_;
  std::vector<std::string> warnings_;
  // Frames that came before the calibration messages (same stamps), at most ~1 s of them.
  std::vector<fusion::CameraFrame> waiting_;
};

}  // namespace orchard::jobs
