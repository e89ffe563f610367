#include "localize/localizer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <future>
#include <mutex>
#include <numeric>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/base/status_macros.h"
#include "fusion/extrinsic_check.h"
#include "fusion/fuse_frame.h"
#include "fusion/lidar_odometry.h"
#include "fusion/point_window.h"
#include "fusion/pose_corrector.h"
#include "fusion/scan_crop.h"
#include "fusion/trajectory.h"
#include "fusion/voxel_map.h"
#include "localize/fruit_assembly.h"
#include "segmentation/label_masks.h"
#include "tracking/frame_tracker.h"

namespace orchard::localize {
namespace {

// The extrinsic check scores its candidates on the pipeline's threads.
fusion::ExtrinsicCheckOptions CheckOptions(const LocalizeOptions& options) {
  fusion::ExtrinsicCheckOptions check = options.extrinsic_check;
  check.threads = std::max(1, options.pipeline.threads);
  return check;
}

using Clock = std::chrono::steady_clock;
using Instances = std::vector<segmentation::Instance>;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

struct PendingFrame {
  fusion::CameraFrame frame;
  std::shared_future<absl::StatusOr<Instances>> instances;
};

}  // namespace

class SessionLocalizer::Impl {
 public:
  Impl(LocalizeOptions options, TreeLayout layout,
       std::unique_ptr<segmentation::Segmenter> segmenter)
      : options_(std::move(options)),
        layout_(std::move(layout)),
        segmenter_(std::move(segmenter)),
        corrector_(options_.pose_correction),
        lidar_odometry_(options_.lidar_odometry),
        window_(options_.window),
        map_(fusion::VoxelMapOptions{options_.pipeline.map_voxel_m}),
        tracker_(options_.tracking),
        extrinsic_check_(CheckOptions(options_)) {}

  // The camera's velocity in its own axes at `t`, from the trajectory 50 ms either side.
  fusion::CameraMotion CameraMotionAt(double t) const {
    constexpr double kH = 0.05;
    const geometry::Pose camera_from_map =
        (trajectory_.AtClamped(t) * rig_->body_from_camera).inverse();
    const geometry::Pose ahead =
        camera_from_map * trajectory_.AtClamped(t + kH) * rig_->body_from_camera;
    const geometry::Pose behind =
        camera_from_map * trajectory_.AtClamped(t - kH) * rig_->body_from_camera;
    const Eigen::AngleAxisd turn(behind.linear().transpose() * ahead.linear());
    fusion::CameraMotion m;
    m.velocity = (ahead.translation() - behind.translation()) / (2 * kH);
    m.angular_velocity = turn.axis() * turn.angle() / (2 * kH);
    return m;
  }

  absl::Status SetRig(const RigState& rig) {
    ORCHARD_RETURN_IF_ERROR(rig.camera.Validate());
    rig_ = rig;
    const Eigen::Vector3d turn(options_.rig.camera_turn_x_deg, options_.rig.camera_turn_y_deg,
                               options_.rig.camera_turn_z_deg);
    const Eigen::Vector3d shift(options_.rig.camera_shift_x_m, options_.rig.camera_shift_y_m,
                                options_.rig.camera_shift_z_m);
    geometry::Pose adjustment = geometry::Pose::Identity();
    if (turn.norm() > 0.0) {
      adjustment.linear() =
          Eigen::AngleAxisd(turn.norm() * M_PI / 180.0, turn.normalized()).matrix();
    }
    adjustment.translation() = shift;
    rig_->body_from_camera = rig_->body_from_camera * adjustment;
    return absl::OkStatus();
  }
  bool HasRig() const { return rig_.has_value(); }

  absl::Status AddPose(const fusion::PoseSample& pose) {
    // With the built-in LiDAR odometry the job does not read an odometry topic; poses given
    // all the same are not used.
    if (options_.odometry_source == "lidar") return absl::OkStatus();
    return AddOdometryPose(pose);
  }

  absl::Status AddOdometryPose(const fusion::PoseSample& pose) {
    if (odometry_.empty()) first_pose_xy_ = pose.map_from_body.translation().head<2>();
    ORCHARD_RETURN_IF_ERROR(odometry_.Add(pose));
    ORCHARD_RETURN_IF_ERROR(ExtendCorrected());
    ResolveGps();
    return Advance(false);
  }

  absl::Status AddGyro(double stamp_s, const Eigen::Vector3d& rate_body) {
    if (options_.odometry_source != "lidar") return absl::OkStatus();
    const Clock::time_point t0 = Clock::now();
    absl::StatusOr<std::vector<fusion::PoseSample>> poses =
        lidar_odometry_.AddGyro(stamp_s, rate_body);
    odometry_s_ += Seconds(t0);
    if (!poses.ok()) return poses.status();
    for (const fusion::PoseSample& p : *poses) ORCHARD_RETURN_IF_ERROR(AddOdometryPose(p));
    return absl::OkStatus();
  }

  absl::Status AddGps(const fusion::GpsSample& gps) {
    if (!std::isfinite(gps.fix.lat_deg) || !std::isfinite(gps.fix.lon_deg) ||
        std::abs(gps.fix.lat_deg) > 90.0 || std::abs(gps.fix.lon_deg) > 180.0) {
      return absl::InvalidArgumentError(
          absl::StrFormat("GPS fix at %.3f s is not a position (lat %g, lon %g)", gps.stamp_s,
                          gps.fix.lat_deg, gps.fix.lon_deg));
    }
    ++summary_.gps_fixes;
    pending_gps_.push_back(gps);
    ResolveGps();
    return absl::OkStatus();
  }

  absl::Status AddScan(fusion::LidarScan scan) {
    ++summary_.scans_received;
    fusion::CropRange(&scan, options_.pipeline.max_point_range_m);
    if (options_.odometry_source == "lidar" && !scan.points.empty()) {
      const Clock::time_point t0 = Clock::now();
      absl::StatusOr<std::vector<fusion::PoseSample>> poses =
          lidar_odometry_.AddScan(scan, rig_ ? rig_->body_from_lidar : body_from_lidar_);
      odometry_s_ += Seconds(t0);
      if (!poses.ok()) return poses.status();
      pending_scans_.push_back(std::move(scan));
      for (const fusion::PoseSample& p : *poses) ORCHARD_RETURN_IF_ERROR(AddOdometryPose(p));
      return Advance(false);
    }
    pending_scans_.push_back(std::move(scan));
    return Advance(false);
  }

  absl::Status AddFrame(fusion::CameraFrame frame) {
    ++summary_.frames_received;
    if (!rig_) {
      ++summary_.frames_skipped["no camera calibration yet"];
      return absl::OkStatus();
    }
    if (frame.bgr.empty() && !frame.labels) {
      ++summary_.frames_skipped["empty image"];
      return absl::OkStatus();
    }
    if (frame.bgr.cols != rig_->camera.width || frame.bgr.rows != rig_->camera.height) {
      if (!frame.bgr.empty()) {
        return absl::InvalidArgumentError(
            absl::StrCat("image at t=", absl::StrFormat("%.3f", frame.stamp_s), " is ",
                         frame.bgr.cols, "x", frame.bgr.rows, " but the camera calibration is ",
                         rig_->camera.width, "x", rig_->camera.height));
      }
    }
    PendingFrame pending;
    pending.instances = StartSegmentation(frame);
    pending.frame = std::move(frame);
    pending_frames_.push_back(std::move(pending));
    return Advance(false);
  }

  int64_t frames_processed() const { return summary_.frames_processed; }

  std::optional<fusion::ExtrinsicCheckResult> CheckExtrinsicNow() {
    if (!options_.extrinsic_check.enabled) return std::nullopt;
    const Clock::time_point t0 = Clock::now();
    fusion::ExtrinsicCheckResult r = extrinsic_check_.Result();
    extrinsic_s_ += Seconds(t0);
    return r;
  }

  std::map<std::string, double> StreamStageSeconds() const {
    return {{"stream.segment_wait", segment_wait_s_},
            {"stream.fuse", fuse_s_},
            {"stream.track", track_s_},
            {"stream.accumulate", accumulate_s_ - correct_s_},
            {"stream.pose_correction", correct_s_},
            {"stream.lidar_odometry", odometry_s_},
            {"stream.extrinsic_check", extrinsic_s_}};
  }
  bool ExtrinsicCheckCanJudge() const {
    return options_.extrinsic_check.enabled && extrinsic_check_.CanJudge();
  }

  absl::StatusOr<LocalizeResult> Finish(const StageCallback& on_stage) {
    auto stage = [&](const std::string& name, double fraction) -> absl::Status {
      return on_stage ? on_stage(name, fraction) : absl::OkStatus();
    };
    if (options_.odometry_source == "lidar") {
      ORCHARD_ASSIGN_OR_RETURN(const std::vector<fusion::PoseSample> rest,
                               lidar_odometry_.Finish());
      for (const fusion::PoseSample& p : rest) ORCHARD_RETURN_IF_ERROR(AddOdometryPose(p));
      const fusion::LidarOdometry::Stats st = lidar_odometry_.stats();
      summary_.lidar_odometry = absl::StrFormat(
          "%d scans (%d turned with the gyro), %.1f m walked, %d registrations rejected; first "
          "pose levelled on %d ground points (roll %.2f deg, pitch %.2f deg)",
          st.scans, st.scans_with_gyro, st.distance_m, st.registration.registrations_rejected,
          st.ground_inliers, st.level_roll_rad * 180 / M_PI, st.level_pitch_rad * 180 / M_PI);
    }
    ORCHARD_RETURN_IF_ERROR(Advance(true));
    for (const auto& [stage, seconds] : StreamStageSeconds()) {
      summary_.stage_seconds[stage] = seconds;
    }
    const Clock::time_point check_start = Clock::now();
    ReportExtrinsicCheck();
    summary_.stage_seconds["stream.extrinsic_check"] = extrinsic_s_ + Seconds(check_start);
    if (options_.pose_correction.enabled) {
      const auto& st = corrector_.stats();
      summary_.pose_correction = absl::StrFormat(
          "%d scans registered (%d converged, %d rejected), largest correction %.3f m", st.scans,
          st.registrations_converged, st.registrations_rejected, st.max_correction_m);
      if (options_.pose_correction.trunks.enabled) {
        absl::StrAppendFormat(&summary_.pose_correction,
                              "; %d stems found, %d matched to %d trunk landmarks",
                              st.trunk_observations, st.trunk_matches, st.trunk_landmarks);
      }
    }
    if (!rig_) {
      return absl::FailedPreconditionError(
          "no camera calibration: the bags have no CameraInfo and none was configured");
    }
    if (summary_.frames_processed == 0) {
      return absl::FailedPreconditionError(
          absl::StrCat("no camera frame could be processed (", summary_.frames_received,
                       " received; each needs odometry poses and LiDAR scans around its time)"));
    }
    std::vector<tracking::Track> tracks = tracker_.Finish();
    summary_.tracks = static_cast<int64_t>(tracks.size());
    summary_.tracker_pairs_refused_lateral = tracker_.stats().pairs_beyond_lateral;
    AssemblyInput input{rig_->camera,  tracker_.views(), std::move(tracks),
                        map_.Points(), layout_,          first_pose_xy_};
    AttachGeoreference(input);
    absl::StatusOr<LocalizeResult> result =
        AssembleFruits(options_, std::move(input), std::move(summary_), stage);
    if (result.ok()) result->extrinsic_check = std::move(extrinsic_result_);
    return result;
  }

 private:
  std::shared_future<absl::StatusOr<Instances>> StartSegmentation(const fusion::CameraFrame& f) {
    if (options_.segmentation.backend == "masks") {
      std::promise<absl::StatusOr<Instances>> p;
      if (!f.labels) {
        p.set_value(absl::FailedPreconditionError("no mask for this frame"));
      } else {
        p.set_value(
            segmentation::InstancesFromLabels(*f.labels, options_.segmentation.min_area_px));
      }
      return p.get_future().share();
    }
    cv::Mat bgr = f.bgr;
    segmentation::Segmenter* seg = segmenter_.get();
    std::mutex* mu = &segment_mutex_;
    const bool serial = seg->Name() == "onnx";
    if (options_.pipeline.threads <= 1) {
      std::promise<absl::StatusOr<Instances>> p;
      p.set_value(seg->Segment(bgr));
      return p.get_future().share();
    }
    return std::async(std::launch::async,
                      [seg, bgr, mu, serial]() -> absl::StatusOr<Instances> {
                        if (serial) {
                          std::lock_guard<std::mutex> lock(*mu);
                          return seg->Segment(bgr);
                        }
                        return seg->Segment(bgr);
                      })
        .share();
  }

  // Moves scans into the window once poses cover them, and processes frames whose LiDAR window
  // is complete. `flush`: the stream ended; process what can be.
  absl::Status Advance(bool flush) {
    const Clock::time_point t0 = Clock::now();
    while (!pending_scans_.empty()) {
      fusion::LidarScan& scan = pending_scans_.front();
      const geometry::Pose& body_from_lidar = rig_ ? rig_->body_from_lidar : body_from_lidar_;
      absl::Status corrected = CorrectPoses(scan, body_from_lidar);
      absl::StatusOr<fusion::PointCloudView> added =
          corrected.ok() ? window_.AddScan(scan, trajectory_, body_from_lidar)
                         : absl::StatusOr<fusion::PointCloudView>(corrected);
      if (absl::IsUnavailable(added.status())) {
        if (!flush) break;
        ++summary_.frames_skipped["scan after the last pose"];
      } else if (absl::IsOutOfRange(added.status())) {
        // before the first pose: never covered
      } else if (!added.ok()) {
        return added.status();
      } else {
        if (summary_.scans_used++ % options_.pipeline.map_every_n_scans == 0) {
          const fusion::PointCloud cropped = CropForMap(*added, scan.stamp_s);
          map_.Add(cropped.view());
        }
      }
      pending_scans_.pop_front();
    }
    accumulate_s_ += Seconds(t0);
    const double half = options_.fusion.window_s / 2;
    while (!pending_frames_.empty()) {
      PendingFrame& pf = pending_frames_.front();
      const double t = pf.frame.stamp_s;
      const bool window_complete =
          window_.latest_time_s() >= t + half && trajectory_.latest_stamp_s() >= t + half;
      if (!window_complete && !flush) {
        // Bound the frames in flight even when LiDAR or poses stop.
        if (pending_frames_.size() < 64) break;
      }
      ORCHARD_RETURN_IF_ERROR(ProcessFrame(pf));
      pending_frames_.pop_front();
      const double keep_from =
          (pending_frames_.empty() ? t : pending_frames_.front().frame.stamp_s) - half - 0.2;
      window_.DropBefore(keep_from);
    }
    return absl::OkStatus();
  }

  // Registers the scan against the session's LiDAR map (pose correction) and extends the
  // corrected trajectory the pipeline uses. Unavailable: odometry does not cover the scan yet.
  absl::Status CorrectPoses(const fusion::LidarScan& scan, const geometry::Pose& body_from_lidar) {
    if (!options_.pose_correction.enabled) return absl::OkStatus();
    const Clock::time_point t0 = Clock::now();
    absl::StatusOr<fusion::PoseCorrector::ScanResult> r =
        corrector_.AddScan(scan, odometry_, body_from_lidar);
    correct_s_ += Seconds(t0);
    if (!r.ok()) return r.status();
    return ExtendCorrected();
  }

  // The trajectory the pipeline uses: odometry, or odometry with the LiDAR correction (held at
  // its latest value past the last registered scan; re-applied once newer corrections exist).
  absl::Status ExtendCorrected() {
    if (!options_.pose_correction.enabled) {
      return trajectory_.Add(odometry_.samples().back());
    }
    const double from = std::min(corrected_until_, odometry_.latest_stamp_s());
    for (auto it = odometry_.samples().rbegin(); it != odometry_.samples().rend(); ++it) {
      if (it->stamp_s < from - 0.3) break;
      fusion::PoseSample p = *it;
      p.map_from_body = corrector_.MapFromOdom(p.stamp_s) * p.map_from_body;
      ORCHARD_RETURN_IF_ERROR(trajectory_.Add(p));
    }
    corrected_until_ = corrector_.latest_corrected_s();
    return absl::OkStatus();
  }

  fusion::PointCloud CropForMap(const fusion::PointCloudView& points, double stamp) const {
    fusion::PointCloud out;
    const geometry::Pose pose = trajectory_.AtClamped(stamp);
    const Eigen::Vector3f c = pose.translation().cast<float>();
    const float r2 =
        static_cast<float>(options_.pipeline.map_max_range_m * options_.pipeline.map_max_range_m);
    for (size_t i = 0; i < points.size; ++i) {
      const float dx = points.x[i] - c.x(), dy = points.y[i] - c.y(), dz = points.z[i] - c.z();
      if (dx * dx + dy * dy + dz * dz > r2) continue;
      out.x.push_back(points.x[i]);
      out.y.push_back(points.y[i]);
      out.z.push_back(points.z[i]);
      out.t.push_back(0.0f);
    }
    return out;
  }

  absl::Status ProcessFrame(PendingFrame& pf) {
    const double t = pf.frame.stamp_s;
    Clock::time_point t0 = Clock::now();
    const absl::StatusOr<Instances>& instances = pf.instances.get();
    segment_wait_s_ += Seconds(t0);
    if (!instances.ok()) {
      if (absl::IsFailedPrecondition(instances.status())) {
        ++summary_.frames_skipped["frame without mask"];
        return absl::OkStatus();
      }
      return absl::Status(
          instances.status().code(),
          absl::StrCat("segmentation of frame ", pf.frame.index, " (t=", absl::StrFormat("%.3f", t),
                       "): ", instances.status().message()));
    }
    if (!trajectory_.Covers(t)) {
      ++summary_.frames_skipped["no pose at image time"];
      return absl::OkStatus();
    }
    if (options_.pipeline.max_turn_rate_dps > 0.0 &&
        CameraMotionAt(t).angular_velocity.norm() * 180.0 / M_PI >
            options_.pipeline.max_turn_rate_dps) {
      ++summary_.frames_skipped["camera turning faster than pipeline.max_turn_rate_dps"];
      return absl::OkStatus();
    }
    t0 = Clock::now();
    fusion::CameraView view;
    view.frame = pf.frame.index;
    view.stamp_s = t;
    view.map_from_camera = trajectory_.AtClamped(t) * rig_->body_from_camera;
    window_.Gather(t, options_.fusion.window_s / 2, &gathered_);
    if (gathered_.empty()) {
      ++summary_.frames_skipped["no LiDAR points around image time"];
      return absl::OkStatus();
    }
    fusion::ProjectPoints(rig_->camera, view.map_from_camera.inverse(), gathered_.view(),
                          options_.fusion.projection(), &projected_);
    ORCHARD_ASSIGN_OR_RETURN(std::vector<fusion::Observation> observations,
                             fusion::FuseFrame(rig_->camera, view, projected_, gathered_.view(),
                                               *instances, options_.fusion));
    fuse_s_ += Seconds(t0);
    if (extrinsic_check_.Wants(summary_.frames_processed)) {
      t0 = Clock::now();
      extrinsic_check_.AddFrame(rig_->camera, view, projected_, gathered_.view(), *instances,
                                CameraMotionAt(t));
      extrinsic_s_ += Seconds(t0);
    }
    summary_.detections += static_cast<int64_t>(observations.size());
    for (const fusion::Observation& o : observations) {
      if (o.HasPoints()) ++summary_.detections_with_points;
    }
    t0 = Clock::now();
    ORCHARD_RETURN_IF_ERROR(tracker_.Step(rig_->camera, view, std::move(observations)));
    track_s_ += Seconds(t0);
    ++summary_.frames_processed;
    return absl::OkStatus();
  }

  void ReportExtrinsicCheck() {
    if (!options_.extrinsic_check.enabled) return;
    extrinsic_result_ = extrinsic_check_.Result();
    const fusion::ExtrinsicCheckResult& r = *extrinsic_result_;
    summary_.extrinsic_check = r.BriefReport();
    if (!r.inconsistent) return;
    const Eigen::Vector3d& t = r.best_turn_deg;
    const Eigen::Vector3d s = 100.0 * r.best_shift_m;
    const double ms = 1000.0 * r.best_time_offset_s;
    summary_.warnings.push_back(absl::StrFormat(
        "the LiDAR-camera extrinsic looks off by about %.2f deg%s%s%s: the masks fit the "
        "LiDAR depth best with the camera turned by (%+.2f, %+.2f, %+.2f) deg about its x, y, z "
        "axes%s%s (mask-ring depth contrast %.3f stated, %.3f turned, %.1f standard errors, "
        "%d masks in %d frames); check the calibration (camera frame, /tf_static or "
        "calibration file)",
        t.norm(), s.norm() > 0.0 ? absl::StrFormat(" and %.1f cm", s.norm()) : "",
        ms != 0.0 ? absl::StrFormat(" and %.0f ms", std::abs(ms)) : "",
        r.at_search_limit ? " or more" : "", t.x(), t.y(), t.z(),
        s.norm() > 0.0 ? absl::StrFormat(" and shifted by (%+.1f, %+.1f, %+.1f) cm along them",
                                         s.x(), s.y(), s.z())
                       : "",
        ms != 0.0 ? absl::StrFormat(", and the images stamped %+.1f ms after their exposure", ms)
                  : "",
        r.score_stated, r.score_best, r.z, r.masks, r.frames));
  }

  // GPS fixes at times the trajectory covers become (map position, fix) pairs.
  void ResolveGps() {
    while (!pending_gps_.empty() && !trajectory_.empty() &&
           pending_gps_.front().stamp_s <= trajectory_.latest_stamp_s()) {
      const fusion::GpsSample& g = pending_gps_.front();
      if (g.stamp_s >= trajectory_.first_stamp_s()) {
        gps_pairs_.push_back({trajectory_.AtClamped(g.stamp_s) * g.antenna_in_body, g.fix});
      }
      pending_gps_.pop_front();
    }
  }

  void AttachGeoreference(AssemblyInput& input) {
    ResolveGps();
    if (summary_.gps_fixes == 0) {
      input.georeference_note = "the bag has no GPS fixes";
      summary_.georeference = "no GPS fixes";
      return;
    }
    absl::StatusOr<geometry::Georeference> g =
        geometry::FitGeoreference(gps_pairs_, options_.georeference);
    if (g.ok()) {
      summary_.georeference = g->BriefReport();
      input.georeference = std::move(*g);
    } else {
      input.georeference_note = std::string(g.status().message());
      summary_.georeference = "no GPS georeference: " + input.georeference_note;
    }
  }

  LocalizeOptions options_;
  TreeLayout layout_;
  std::unique_ptr<segmentation::Segmenter> segmenter_;
  std::mutex segment_mutex_;
  std::optional<RigState> rig_;
  geometry::Pose body_from_lidar_ = geometry::Pose::Identity();
  fusion::Trajectory odometry_;
  fusion::Trajectory trajectory_;  // corrected
  fusion::PoseCorrector corrector_;
  fusion::LidarOdometry lidar_odometry_;
  double odometry_s_ = 0.0;
  double corrected_until_ = 0.0;
  fusion::PointWindow window_;
  fusion::VoxelMap map_;
  fusion::PointCloud gathered_;
  fusion::ProjectedPoints projected_;
  tracking::FrameTracker tracker_;
  fusion::ExtrinsicCheck extrinsic_check_;
  std::optional<fusion::ExtrinsicCheckResult> extrinsic_result_;
  std::deque<fusion::LidarScan> pending_scans_;
  std::deque<PendingFrame> pending_frames_;
  std::deque<fusion::GpsSample> pending_gps_;
  std::vector<geometry::GeoFixPair> gps_pairs_;
  LocalizeSummary summary_;
  Eigen::Vector2d first_pose_xy_ = Eigen::Vector2d::Zero();
  double segment_wait_s_ = 0, fuse_s_ = 0, track_s_ = 0, accumulate_s_ = 0, correct_s_ = 0;
  double extrinsic_s_ = 0;
};

absl::StatusOr<std::unique_ptr<SessionLocalizer>> SessionLocalizer::Create(
    const LocalizeOptions& options, TreeLayout layout) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<segmentation::Segmenter> segmenter;
  if (options.segmentation.backend != "masks") {
    ORCHARD_ASSIGN_OR_RETURN(segmenter, segmentation::MakeSegmenter(options.segmentation));
  }
  return std::unique_ptr<SessionLocalizer>(new SessionLocalizer(
      std::make_unique<Impl>(options, std::move(layout), std::move(segmenter))));
}

SessionLocalizer::SessionLocalizer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SessionLocalizer::~SessionLocalizer() = default;
absl::Status SessionLocalizer::SetRig(const RigState& rig) { return impl_->SetRig(rig); }
bool SessionLocalizer::HasRig() const { return impl_->HasRig(); }
absl::Status SessionLocalizer::AddPose(const fusion::PoseSample& p) { return impl_->AddPose(p); }
absl::Status SessionLocalizer::AddScan(fusion::LidarScan s) { return impl_->AddScan(std::move(s)); }
absl::Status SessionLocalizer::AddGyro(double stamp_s, const Eigen::Vector3d& rate_body) {
  return impl_->AddGyro(stamp_s, rate_body);
}
absl::Status SessionLocalizer::AddGps(const fusion::GpsSample& g) { return impl_->AddGps(g); }
absl::Status SessionLocalizer::AddFrame(fusion::CameraFrame f) {
  return impl_->AddFrame(std::move(f));
}
int64_t SessionLocalizer::frames_processed() const { return impl_->frames_processed(); }

std::optional<fusion::ExtrinsicCheckResult> SessionLocalizer::CheckExtrinsicNow() {
  return impl_->CheckExtrinsicNow();
}
std::map<std::string, double> SessionLocalizer::StreamStageSeconds() const {
  return impl_->StreamStageSeconds();
}
bool SessionLocalizer::ExtrinsicCheckCanJudge() const { return impl_->ExtrinsicCheckCanJudge(); }
absl::StatusOr<LocalizeResult> SessionLocalizer::Finish(const StageCallback& on_stage) {
  return impl_->Finish(on_stage);
}

}  // namespace orchard::localize
