#pragma once

// The 3D localization of one session (METHOD.md section B), as a streaming state machine:
// feed calibration, poses, scans and camera frames in bag time order, then Finish().
// Memory is bounded by the LiDAR window and the open tracks, not by the session length.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "fusion/extrinsic_check.h"
#include "fusion/sensor_data.h"
#include "geometry/camera_model.h"
#include "geometry/georeference.h"
#include "geometry/pose.h"
#include "localize/localize_options.h"
#include "trees/tree_layout.h"

namespace orchard::localize {

// The rig as far as the pipeline needs it.
struct RigState {
  geometry::CameraModel camera;
  geometry::Pose body_from_camera = geometry::Pose::Identity();
  geometry::Pose body_from_lidar = geometry::Pose::Identity();
};

struct FruitObservationSummary {
  int64_t frame = 0;
  double stamp_s = 0.0;
  double box_x0 = 0, box_y0 = 0, box_x1 = 0, box_y1 = 0;
  double u = 0, v = 0;
};

struct LocalizedFruit {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // map (session odometry) frame
  std::optional<double> diameter_m;
  std::optional<double> diameter_sigma_m;
  std::string size_method;
  int size_points = 0;
  std::string tree;  // empty: not assigned
  std::vector<FruitObservationSummary> observations;
};

struct LocalizedTree {
  std::string id;
  std::string row;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  bool detected = false;  // from trunks in this session's LiDAR map (else the imported layout)
};

struct LocalizeSummary {
  int64_t frames_received = 0;
  int64_t frames_processed = 0;
  std::map<std::string, int64_t> frames_skipped;  // reason -> count
  int64_t scans_received = 0;
  int64_t scans_used = 0;
  int64_t detections = 0;
  int64_t detections_with_points = 0;
  int64_t tracks = 0;
  int64_t tracker_pairs_refused_lateral = 0;  // tracking.max_lateral_m
  int64_t tracks_merged_by_reid = 0;
  int64_t tracks_merged_by_sphere = 0;
  int64_t tracks_merged_by_one_sphere = 0;  // included in tracks_merged_by_sphere
  int64_t tracks_merged_by_fragment = 0;
  int64_t fragment_merges_refused_lateral = 0;  // fragment_merge.max_lateral_m
  int64_t tracks_dropped_by_count_rule = 0;
  int64_t tracks_counted_isolated = 0;       // count.isolated_*: not included in the dropped ones
  int64_t tracks_dropped_by_visibility = 0;  // never seen well (pipeline visibility rule)
  double median_mask_px = 0.0;               // median equivalent diameter of the masks
  double median_apparent_diameter_m = 0.0;   // the same at the masks' depths, metres
  bool small_fruit_rules = false;            // LocalizeOptions::small_fruit applied
  double walk_speed_mps = 0.0;               // median camera speed between frames
  double estimated_miss_rate = 0.0;          // the detector's, per frame (tracking/miss_rate.h)
  int64_t miss_rate_steps = 0;               // the steps it was estimated from
  bool missed_frames_filled = false;         // LocalizeOptions::missed_frames: gaps filled
  bool more_visible_frames = false;          // ... or one more well-seen mask asked for
  int64_t fruits = 0;
  int64_t fruits_sized = 0;
  int64_t fruits_with_tree = 0;
  int64_t trunks_detected = 0;
  std::string tree_source;      // "imported", "imported+gps", ..., "detected", "none"
  int64_t gps_fixes = 0;        // received
  std::string georeference;     // the GPS georeference's brief report, or why there is none
  std::string pose_correction;  // LiDAR pose correction report (empty: disabled)
  std::string lidar_odometry;   // the built-in LiDAR odometry's report (empty: not used)
  std::string extrinsic_check;  // the extrinsic rotation check's report (empty: disabled)
  std::string refinement_report;
  bool refinement_converged = false;
  double refinement_initial_cost = 0.0;
  double refinement_final_cost = 0.0;
  std::map<std::string, double> stage_seconds;
  std::vector<std::string> warnings;

  std::string BriefReport() const;
};

struct LocalizeResult {
  std::vector<LocalizedFruit> fruits;
  std::vector<LocalizedTree> trees;
  std::optional<geometry::Georeference> georeference;  // the session's map frame on the earth
  std::optional<fusion::ExtrinsicCheckResult> extrinsic_check;  // when enabled
  LocalizeSummary summary;
};

// Stage callback: called when a finishing stage starts (name, fraction of Finish done). A
// non-OK status (cancellation) stops the work and is returned by Finish().
using StageCallback = std::function<absl::Status(const std::string& stage, double fraction)>;

struct GeodeticTree {
  std::string id;
  std::string row;
  geometry::Geodetic position;  // altitude unused
};

// The orchard's imported tree layout, in the map frame of its first session, or in lat/lon.
struct TreeLayout {
  std::vector<trees::TreeLayoutEntry> trees;
  // True when this session is that first session (positions need no alignment); otherwise
  // the layout is aligned to the trunks detected in this session's map.
  bool in_session_frame = true;
  // Used when `trees` is empty: placed in the session's map by its GPS georeference, then
  // aligned to the detected trunks.
  std::vector<GeodeticTree> geodetic_trees;
};

class SessionLocalizer {
 public:
  // `layout` may be empty: trees then come from trunks detected in the session's LiDAR map.
  static absl::StatusOr<std::unique_ptr<SessionLocalizer>> Create(const LocalizeOptions& options,
                                                                  TreeLayout layout = {});
  ~SessionLocalizer();

  absl::Status SetRig(const RigState& rig);
  bool HasRig() const;
  absl::Status AddPose(const fusion::PoseSample& pose);
  absl::Status AddScan(fusion::LidarScan scan);
  // The body's angular velocity (body frame, rad/s), for the built-in LiDAR odometry's turns;
  // ignored unless odometry_source is "lidar".
  absl::Status AddGyro(double stamp_s, const Eigen::Vector3d& rate_body);
  absl::Status AddGps(const fusion::GpsSample& gps);
  absl::Status AddFrame(fusion::CameraFrame frame);

  // Frames processed so far (for progress).
  int64_t frames_processed() const;

  // The extrinsic check on the frames processed so far (nullopt when disabled). Its time counts
  // in the "stream.extrinsic_check" stage.
  std::optional<fusion::ExtrinsicCheckResult> CheckExtrinsicNow();
  // Whether that check would have enough masks to judge (ExtrinsicCheckResult::checked).
  bool ExtrinsicCheckCanJudge() const;

  // The stream's sub-stages so far ("stream.fuse", ...: LocalizeSummary::stage_seconds), for a
  // pass that stops before Finish.
  std::map<std::string, double> StreamStageSeconds() const;

  absl::StatusOr<LocalizeResult> Finish(const StageCallback& on_stage = nullptr);

 private:
  class Impl;
  explicit SessionLocalizer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace orchard::localize
