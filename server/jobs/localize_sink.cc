#include "server/jobs/localize_sink.h"

#include <deque>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "common/base/status_macros.h"

namespace orchard::jobs {

LocalizeSink::LocalizeSink(localize::SessionLocalizer* localizer,
                           std::optional<geometry::RigCalibration> fallback,
                           std::function<absl::Status(double)> on_frame, RigFrames frames)
    : localizer_(localizer),
      fallback_(std::move(fallback)),
      on_frame_(std::move(on_frame)),
      frames_(std::move(frames)) {}

absl::Status LocalizeSink::OnCameraModel(const geometry::CameraModel& camera, double stamp_s) {
  if (rig_set_ && camera_ &&
      (camera.width != camera_->width || camera.height != camera_->height ||
       std::abs(camera.fx - camera_->fx) > 1e-6 || std::abs(camera.cx - camera_->cx) > 1e-6)) {
    return absl::InvalidArgumentError(absl::StrFormat(
        "camera_info changed at t=%.3f (%dx%d fx=%.2f -> %dx%d fx=%.2f): one session needs one "
        "camera calibration",
        stamp_s, camera_->width, camera_->height, camera_->fx, camera.width, camera.height,
        camera.fx));
  }
  camera_ = camera;
  return absl::OkStatus();
}

absl::Status LocalizeSink::OnStaticTransform(const std::string& parent, const std::string& child,
                                             const geometry::Pose& parent_from_child) {
  transforms_[{parent, child}] = parent_from_child;
  return absl::OkStatus();
}

std::optional<geometry::Pose> LocalizeSink::Lookup(const std::string& from,
                                                   const std::string& to) const {
  // from_T_node over a breadth-first walk of the static transform tree, both directions.
  std::map<std::string, geometry::Pose> reached = {{from, geometry::Pose::Identity()}};
  std::deque<std::string> queue = {from};
  while (!queue.empty()) {
    const std::string node = queue.front();
    queue.pop_front();
    if (node == to) return reached[node];
    for (const auto& [edge, pose] : transforms_) {
      std::string next;
      geometry::Pose step;
      if (edge.first == node) {
        next = edge.second;
        step = pose;
      } else if (edge.second == node) {
        next = edge.first;
        step = pose.inverse();
      } else {
        continue;
      }
      if (reached.count(next)) continue;
      reached[next] = reached[node] * step;
      queue.push_back(next);
    }
  }
  return std::nullopt;
}

absl::Status LocalizeSink::ResolveRig(double stamp_s) {
  localize::RigState rig;
  std::vector<std::string> sources;
  if (camera_) {
    rig.camera = *camera_;
    sources.push_back("intrinsics from camera_info");
  } else if (fallback_) {
    rig.camera = fallback_->camera;
    sources.push_back("intrinsics from the calibration file");
  } else {
    return absl::FailedPreconditionError(absl::StrFormat(
        "no camera intrinsics at the first image (t=%.3f): the bags have no camera_info and no "
        "calibration file was configured",
        stamp_s));
  }
  if (auto p = Lookup(frames_.body, frames_.camera)) {
    rig.body_from_camera = *p;
    sources.push_back(
        absl::StrCat("extrinsic from /tf_static (", frames_.body, " -> ", frames_.camera, ")"));
    if (fallback_ && (fallback_->body_from_camera.translation() - p->translation()).norm() > 0.05) {
      warnings_.push_back(
          "the calibration file's LiDAR-camera extrinsic differs from /tf_static by more than "
          "5 cm; /tf_static is used");
    }
  } else if (fallback_) {
    rig.body_from_camera = fallback_->body_from_camera;
    sources.push_back("extrinsic from the calibration file");
  } else {
    return absl::FailedPreconditionError(absl::StrFormat(
        "no LiDAR-camera extrinsic at the first image (t=%.3f): /tf_static has no %s -> %s "
        "transform and no calibration file was configured",
        stamp_s, frames_.body, frames_.camera));
  }
  if (auto p = Lookup(frames_.body, frames_.lidar)) {
    rig.body_from_lidar = *p;
  } else if (fallback_) {
    rig.body_from_lidar = fallback_->body_from_lidar;
  }
  ORCHARD_RETURN_IF_ERROR(localizer_->SetRig(rig));
  rig_set_ = true;
  stated_body_from_camera_ = rig.body_from_camera;
  rig_source_ = absl::StrJoin(sources, "; ");
  return absl::OkStatus();
}

absl::Status LocalizeSink::OnPose(const fusion::PoseSample& pose) {
  return localizer_->AddPose(pose);
}

absl::Status LocalizeSink::OnGps(const bag::GpsFix& fix) {
  fusion::GpsSample sample{fix.stamp_s, {fix.latitude_deg, fix.longitude_deg, fix.altitude_m}};
  // The antenna's lever arm from /tf_static when the fix's frame is in it (else the body origin).
  if (!fix.frame_id.empty() && fix.frame_id != frames_.body) {
    if (std::optional<geometry::Pose> p = Lookup(frames_.body, fix.frame_id)) {
      sample.antenna_in_body = p->translation();
    }
  }
  return localizer_->AddGps(sample);
}

absl::Status LocalizeSink::OnImu(const bag::ImuSample& imu) {
  std::optional<geometry::Pose> body_from_imu;
  if (!imu.frame_id.empty() && imu.frame_id != frames_.body) {
    body_from_imu = Lookup(frames_.body, imu.frame_id);
  } else if (imu.frame_id == frames_.body) {
    body_from_imu = geometry::Pose::Identity();
  }
  if (!body_from_imu) body_from_imu = Lookup(frames_.body, frames_.lidar);
  if (!body_from_imu && fallback_) body_from_imu = fallback_->body_from_lidar;
  const Eigen::Matrix3d rotation =
      body_from_imu ? Eigen::Matrix3d(body_from_imu->linear()) : Eigen::Matrix3d::Identity();
  return localizer_->AddGyro(imu.stamp_s, rotation * imu.angular_velocity);
}

absl::Status LocalizeSink::OnScan(fusion::LidarScan scan) {
  if (!rig_set_ && !transforms_.empty()) {
    // Scans need body_from_lidar before the first image resolves the whole rig.
    if (auto p = Lookup(frames_.body, frames_.lidar); p && !localizer_->HasRig() && camera_) {
      ORCHARD_RETURN_IF_ERROR(ResolveRig(scan.stamp_s));
    }
  }
  const double stamp = scan.stamp_s;
  ORCHARD_RETURN_IF_ERROR(localizer_->AddScan(std::move(scan)));
  return on_scan_ ? on_scan_(stamp) : absl::OkStatus();
}

absl::Status LocalizeSink::OnFrame(fusion::CameraFrame frame) {
  if (!rig_set_) {
    absl::Status rig = ResolveRig(frame.stamp_s);
    if (!rig.ok()) {
      // /tf_static or camera_info may follow the first images of the same instant.
      if (!absl::IsFailedPrecondition(rig) ||
          (!waiting_.empty() && frame.stamp_s - waiting_.front().stamp_s > 1.0)) {
        return rig;
      }
      waiting_.push_back(std::move(frame));
      return absl::OkStatus();
    }
  }
  ORCHARD_RETURN_IF_ERROR(Flush());
  const double stamp = frame.stamp_s;
  ORCHARD_RETURN_IF_ERROR(localizer_->AddFrame(std::move(frame)));
  return on_frame_ ? on_frame_(stamp) : absl::OkStatus();
}

absl::Status LocalizeSink::Flush() {
  if (waiting_.empty()) return absl::OkStatus();
  if (!rig_set_) ORCHARD_RETURN_IF_ERROR(ResolveRig(waiting_.front().stamp_s));
  std::vector<fusion::CameraFrame> frames = std::move(waiting_);
  waiting_.clear();
  for (fusion::CameraFrame& f : frames) ORCHARD_RETURN_IF_ERROR(localizer_->AddFrame(std::move(f)));
  return absl::OkStatus();
}

}  // namespace orchard::jobs
