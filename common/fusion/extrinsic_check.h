#pragma once

// A check of the LiDAR-camera extrinsic rotation from the session's own data (ours): at the
// right rotation a fruit mask's LiDAR points lie in front of the points in a ring around the
// mask. Every n-th frame's usable masks are kept with their nearby points; at the end the
// points are re-projected with the camera turned by small angles, and each turn is scored by
// the mask-ring depth contrast: the share of (mask point, ring point) pairs whose ring point is
// more than a margin farther. A mask pushed off its fruit scores low whether it lands on a flat
// surface (no contrast) or next to the fruit (the fruit in the ring), so the score peaks at the
// rotation that puts the masks on their fruit. Memory: the kept masks with their points (12 bytes
// each; 1000-1500 a mask in the simulator's row sessions, about 15 KB a mask), at most max_masks.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "fusion/observation.h"
#include "fusion/point_cloud.h"
#include "fusion/projection.h"
#include "geometry/camera_model.h"
#include "segmentation/instance.h"

namespace orchard::fusion {

struct ExtrinsicCheckOptions {
  bool enabled = true;
  // When the check warns, the job localizes the session again with the camera turned by the
  // best turn (LocalizeOptions::rig); up to twice the time then (less with early_fraction).
  bool correct = true;
  // With `correct`, the job also checks once this share of the session has streamed (at its
  // next checkpoint, every 25 frames, and again at the later ones while too few masks are kept to
  // judge), and starts again corrected at once when the check warns then (0: only at the end).
  // 0.25 (was 0.35): row 401 at the rig's rates with images 30 ms late checked at 29 % instead of
  // 35 %, found 30.0 ms (32.5 ms and a 0.09 deg turn at 35 %), counted as the exact bag does
  // (+2.1 %, +2.8 % at 0.35) and took 0.51 x real time (0.56 x) in back-to-back runs.
  // 0.15 (was 0.25), checking at 18 % instead of 29-30 %, back to back at the rig's rates:
  // tuning row 403 with images 30 ms late 0.56 -> 0.47 x (count +0.8 -> +1.2 %), with a 0.5 deg
  // rotation 0.51 -> 0.41 x (0.0 -> +0.8 %); held-out row 401 late 0.61 -> 0.51 x in a slow hour
  // (+2.1 -> +0.3 %).
  double early_fraction = 0.15;
  // With `correct`, a job whose parameters set no camera turn starts from the turn of the
  // orchard's latest job whose check confirmed it, when that job's stated extrinsic is this
  // session's: the rig is the same from visit to visit.
  bool reuse = true;
  int every_n_frames = 2;         // frames scored: every n-th one handed to AddFrame
  int max_masks = 2000;           // masks kept; past it every other kept frame is dropped
  double max_angle_deg = 1.0;     // the search's bound on each axis of the turn
  double initial_step_deg = 0.4;  // coordinate search: steps halved down to final_step_deg
  double final_step_deg = 0.05;
  // The camera's position across the line of sight (its x and y) is searched too, within
  // +-max_shift_m on each axis (0: the rotation only), in steps of shift_step_m_per_deg times
  // the turn's step. A shift of the camera by s moves a point at depth z by about f s / z
  // pixels: at one depth it looks like a turn, and the fruit's spread in depth tells the two
  // apart.
  double max_shift_m = 0.0;
  double shift_step_m_per_deg = 0.025;
  // The camera's time offset (image stamp minus exposure) is searched too, within
  // +-max_time_offset_s (0: not), in steps of time_step_s_per_deg times the turn's step: each
  // kept frame's camera is moved along its motion (AddFrame's `motion`) by that much time.
  double max_time_offset_s = 0.05;
  double time_step_s_per_deg = 0.05;
  // After the coordinate search, when it moved off the stated pose: pairs of coordinates moved
  // together too, so the search can follow a ridge where one coordinate makes up for another.
  bool ridge_moves = true;
  int ring_px = 3;       // width of the ring around each mask
  int min_mask_px = 40;  // smaller masks are not kept
  // Of the kept masks only those at least as large as this quantile of their areas are scored:
  // the small masks of a session are mostly slivers of fruit behind leaves, with occluders in
  // their rings.
  double min_area_quantile = 0.5;
  int min_points = 4;              // in the mask and in its ring, at the stated rotation
  int max_points_per_mask = 2000;  // the nearby points of a mask, thinned to at most this many
  double depth_margin_m = 0.02;    // a ring point counts as behind the mask point when farther
  // Diagnostics (0: off): Result() also scores turns about each axis alone, in these steps up
  // to +-max_angle_deg (ExtrinsicCheckResult::profile).
  double profile_step_deg = 0.0;
  // Threads that score the masks of each candidate (the localizer gives pipeline.threads); the
  // result does not depend on it.
  int threads = 1;

  // The warning: the best turn is at least warn_angle_deg and better than the stated rotation
  // by at least min_z standard errors of its gain, on at least min_masks masks. The gain is
  // taken over blocks of block_frames consecutive kept frames, since neighbouring frames see
  // the same fruit.
  double warn_angle_deg = 0.3;
  double warn_shift_m = 0.01;         // or the best shift at least this long
  double warn_time_offset_s = 0.008;  // or the best time offset at least this long
  double min_z = 4.0;
  int min_masks = 200;
  int block_frames = 5;

  absl::Status Validate() const;
};

struct ExtrinsicCheckResult {
  int frames = 0;  // frames with at least one kept mask
  int masks_kept = 0;
  int masks = 0;         // scored (min_area_quantile)
  int64_t points = 0;    // LiDAR points with the scored masks
  bool checked = false;  // enough masks to judge
  // The turn of the camera (rotation vector, camera axes x right, y down, z forward, degrees)
  // that fits best: the stated map_from_camera times this rotation.
  Eigen::Vector3d best_turn_deg = Eigen::Vector3d::Zero();
  // With max_shift_m: the camera's shift along its x and y axes (metres; z is 0) with that
  // turn, the stated map_from_camera times [turn | shift].
  Eigen::Vector3d best_shift_m = Eigen::Vector3d::Zero();
  // With max_time_offset_s: how much later than its exposure each image is stamped, on top of
  // the offset in use (seconds).
  double best_time_offset_s = 0.0;
  bool at_search_limit = false;  // some axis at its bound: the error may be larger
  double score_stated = 0.0;     // mean mask-ring contrast at the stated rotation
  double score_best = 0.0;       // at the best turn
  double z = 0.0;  // the best turn's gain over the stated rotation, in standard errors (blocks)
  int evaluations = 0;
  bool inconsistent = false;
  // With profile_step_deg: per axis, (turn about that axis alone in degrees, contrast).
  std::vector<std::vector<std::pair<double, double>>> profile;

  std::string BriefReport() const;
};

// How the camera moves at a frame, in its own axes: d/dt map_from_camera = map_from_camera x
// [angular_velocity | velocity].
struct CameraMotion {
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();          // m/s
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();  // rad/s
};

// A candidate correction of the stated camera: map_from_camera(stamp - time_offset_s) x
// [turn | shift].
struct ExtrinsicCorrection {
  Eigen::Vector3d turn_deg = Eigen::Vector3d::Zero();
  Eigen::Vector3d shift_m = Eigen::Vector3d::Zero();
  double time_offset_s = 0.0;
};

// One kept mask: its class bitmap over the box padded by the ring and the search's largest
// shift, and the LiDAR points that project there, in the stated camera frame.
struct ExtrinsicMaskSample {
  int frame = 0;    // index among the kept frames
  int area_px = 0;  // of the mask
  cv::Rect area;    // image pixels covered by `classes`
  cv::Mat classes;  // CV_8UC1: 1 in the mask, 2 in its ring (outside every mask), 0 else
  std::vector<Eigen::Vector3f> points;
  CameraMotion motion;  // of its frame
};

class ExtrinsicCheck {
 public:
  explicit ExtrinsicCheck(ExtrinsicCheckOptions options = {});

  // True when the frame with this number (0, 1, ... over the frames handed over) is scored.
  bool Wants(int64_t frame_number) const;

  // Keeps the frame's usable masks with their nearby points. `projected` is `points` projected
  // with view.map_from_camera^-1 (ProjectPoints).
  void AddFrame(const geometry::CameraModel& camera, const CameraView& view,
                const ProjectedPoints& projected, const PointCloudView& points,
                const std::vector<segmentation::Instance>& instances,
                const CameraMotion& motion = {});

  // Searches the turn (coordinate search with halving steps from the stated rotation).
  ExtrinsicCheckResult Result() const;

  // The mean contrast of the kept masks with the camera turned by `turn_deg`, and per block of
  // block_frames kept frames (-1 where a block has no mask).
  double Score(const Eigen::Vector3d& turn_deg, std::vector<double>* per_block = nullptr) const {
    return Score(ExtrinsicCorrection{turn_deg}, per_block);
  }
  // The same with the camera also shifted and its time offset changed.
  double Score(const ExtrinsicCorrection& correction,
               std::vector<double>* per_block = nullptr) const;

  const std::vector<ExtrinsicMaskSample>& masks() const { return masks_; }
  // The kept masks that Result() scores (min_area_quantile): ExtrinsicCheckResult::masks.
  int ScoredMasks() const;
  // Whether Result() would have enough masks to judge (ExtrinsicCheckResult::checked).
  bool CanJudge() const { return ScoredMasks() >= options_.min_masks; }

 private:
  void Thin();
  int MinScoredArea() const;

  ExtrinsicCheckOptions options_;
  std::optional<geometry::CameraModel> camera_;
  int stride_ = 1;  // multiples of every_n_frames kept (doubles when max_masks is reached)
  int frames_ = 0;  // kept frames
  std::vector<ExtrinsicMaskSample> masks_;
};
// The mask-ring contrast of one mask: the share of (mask, ring) depth pairs whose ring depth
// exceeds the mask depth by more than `margin`; -1 when either set has fewer than min_points.
double MaskRingContrast(std::vector<float> mask_depths, std::vector<float> ring_depths,
                        double margin, int min_points);

}  // namespace orchard::fusion
