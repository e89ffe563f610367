#include "tracking/frame_tracker.h"

#include <algorithm>
#include <opencv2/core.hpp>
#include <optional>
#include <utility>

#include "absl/strings/str_cat.h"
#include "assignment/hungarian.h"
#include "base/status_macros.h"

namespace orchard::tracking {
namespace {

// A track's footprint in the new frame, or its last mask when it has no points (fallback).
struct Reference {
  cv::Rect box;
  cv::Mat mask;
  int area_px = 0;
};

// The observation's mask moved by the pixel motion of its centroid from its own view to `view`.
Reference MovedMaskOf(const fusion::Observation& o, const fusion::CameraView& own,
                      const geometry::CameraModel& camera, const fusion::CameraView& view) {
  const std::optional<Eigen::Vector2d> from =
      geometry::Project(camera, own.map_from_camera.inverse() * o.centroid_map);
  const std::optional<Eigen::Vector2d> to =
      geometry::Project(camera, view.map_from_camera.inverse() * o.centroid_map);
  if (!from || !to) return {};
  const Eigen::Vector2d d = *to - *from;
  cv::Rect box = o.box;
  box.x += static_cast<int>(std::lround(d.x()));
  box.y += static_cast<int>(std::lround(d.y()));
  return {box, o.mask, o.area_px};
}

Reference ReferenceOf(const Track& track, const geometry::CameraModel& camera,
                      const std::vector<fusion::CameraView>& views, const fusion::CameraView& view,
                      const TrackerOptions& options) {
  std::vector<const fusion::Observation*> with_points;
  for (auto it = track.observations.rbegin(); it != track.observations.rend(); ++it) {
    if (static_cast<int>(with_points.size()) == options.reference_observations) break;
    if (it->HasPoints()) with_points.push_back(&*it);
  }
  Reference reference;
  if (!with_points.empty()) {
    ProjectedMask projected;
    if (with_points.size() == 1) {
      projected = ProjectFootprint(camera, view.map_from_camera, with_points[0]->points_map,
                                   options.footprint);
    } else {
      std::vector<Eigen::Vector3f> points;
      for (const fusion::Observation* o : with_points) {
        points.insert(points.end(), o->points_map.begin(), o->points_map.end());
      }
      projected = ProjectFootprint(camera, view.map_from_camera, points, options.footprint);
    }
    const fusion::Observation& latest = *with_points.front();
    if (options.min_footprint_coverage > 0.0 &&
        projected.area_px < options.min_footprint_coverage * latest.area_px) {
      if (const fusion::CameraView* own = FindView(views, latest.frame)) {
        Reference moved = MovedMaskOf(latest, *own, camera, view);
        if (moved.area_px > 0) return moved;
      }
    }
    reference.box = projected.box;
    reference.mask = std::move(projected.mask);
    reference.area_px = projected.area_px;
  } else if (options.fallback_to_mask_iou) {
    const fusion::Observation& last = track.observations.back();
    reference.box = last.box;
    reference.mask = last.mask;
    reference.area_px = last.area_px;
  }
  return reference;
}

const fusion::Observation* LatestWithPoints(const Track& track) {
  for (auto it = track.observations.rbegin(); it != track.observations.rend(); ++it) {
    if (it->HasPoints()) return &*it;
  }
  return nullptr;
}

absl::Status CheckObservation(const fusion::Observation& o, int64_t frame) {
  if (o.frame != frame) {
    return absl::InvalidArgumentError(
        absl::StrCat("observation of frame ", o.frame, " given with the view of frame ", frame));
  }
  if (o.mask.type() != CV_8UC1 || o.mask.rows != o.box.height || o.mask.cols != o.box.width) {
    return absl::InvalidArgumentError(absl::StrCat("observation ", o.instance, " of frame ", frame,
                                                   ": mask must be CV_8UC1 of box size"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status TrackerOptions::Validate() const {
  if (!(min_iou > 0.0 && min_iou <= 1.0)) {
    return absl::InvalidArgumentError("tracker min_iou must be in (0, 1]");
  }
  if (max_missed_frames < 0) {
    return absl::InvalidArgumentError("tracker max_missed_frames must be >= 0");
  }
  if (!(min_footprint_coverage >= 0.0 && min_footprint_coverage <= 1.0)) {
    return absl::InvalidArgumentError("tracker min_footprint_coverage must be in [0, 1]");
  }
  if (!(max_centroid_distance_m >= 0.0)) {
    return absl::InvalidArgumentError("tracker max_centroid_distance_m must be >= 0");
  }
  if (!(max_lateral_m >= 0.0)) {
    return absl::InvalidArgumentError("tracker max_lateral_m must be >= 0");
  }
  if (reference_observations < 1) {
    return absl::InvalidArgumentError("tracker reference_observations must be >= 1");
  }
  return footprint.Validate();
}

FrameTracker::FrameTracker(const TrackerOptions& options) : options_(options) {}

void FrameTracker::StartTrack(fusion::Observation observation) {
  Track track;
  track.id = next_id_++;
  track.observations.push_back(std::move(observation));
  active_.push_back({std::move(track), 0});
  ++stats_.tracks_started;
}

absl::Status FrameTracker::Step(const geometry::CameraModel& camera, const fusion::CameraView& view,
                                std::vector<fusion::Observation> observations) {
  ORCHARD_RETURN_IF_ERROR(options_.Validate());
  ORCHARD_RETURN_IF_ERROR(camera.Validate());
  if (!views_.empty() && view.frame <= views_.back().frame) {
    return absl::InvalidArgumentError(
        absl::StrCat("frames must increase: frame ", view.frame, " after ", views_.back().frame));
  }
  for (fusion::Observation& o : observations) {
    ORCHARD_RETURN_IF_ERROR(CheckObservation(o, view.frame));
    if (o.mask.isSubmatrix()) o.mask = o.mask.clone();
    o.area_px = cv::countNonZero(o.mask);
  }
  views_.push_back(view);

  FrameTrackingStats frame_stats;
  frame_stats.frame = view.frame;
  frame_stats.observations = static_cast<int>(observations.size());
  for (const fusion::Observation& o : observations) {
    frame_stats.observations_without_points += o.HasPoints() ? 0 : 1;
  }
  frame_stats.active_tracks = static_cast<int>(active_.size());

  // Cost matrix [C_IoU | C_u]: rows are active tracks, columns the new observations then one
  // "stay unmatched" column per track.
  const int n = static_cast<int>(active_.size());
  const int m = static_cast<int>(observations.size());
  std::vector<int> observation_track(m, -1);
  std::vector<bool> track_matched(n, false);
  if (n > 0 && m > 0) {
    Eigen::MatrixXd iou = Eigen::MatrixXd::Zero(n, m);
    for (int i = 0; i < n; ++i) {
      const Reference reference = ReferenceOf(active_[i].track, camera, views_, view, options_);
      if (reference.area_px == 0) continue;
      const fusion::Observation* latest =
          options_.max_centroid_distance_m > 0.0 ? LatestWithPoints(active_[i].track) : nullptr;
      const std::optional<Eigen::Vector3d> center =
          options_.max_lateral_m > 0.0 ? MeanCentroid(active_[i].track) : std::nullopt;
      for (int j = 0; j < m; ++j) {
        const fusion::Observation& o = observations[j];
        if ((reference.box & o.box).empty()) continue;
        if (latest != nullptr && o.HasPoints() &&
            (o.centroid_map - latest->centroid_map).norm() > options_.max_centroid_distance_m) {
          ++stats_.pairs_beyond_centroid_distance;
          continue;
        }
        if (center) {
          const std::optional<double> lateral = LateralOffsetM(camera, view, *center, o);
          if (lateral && *lateral > options_.max_lateral_m) {
            ++stats_.pairs_beyond_lateral;
            continue;
          }
        }
        iou(i, j) =
            MaskIoU(reference.box, reference.mask, reference.area_px, o.box, o.mask, o.area_px);
        if (iou(i, j) > 0.0 && iou(i, j) < options_.min_iou) ++stats_.pairs_below_min_iou;
      }
    }
    Eigen::MatrixXd cost(n, m + n);
    cost.leftCols(m) = Eigen::MatrixXd::Ones(n, m) - iou;
    cost.rightCols(n).setConstant(1.0 - options_.min_iou);
    ORCHARD_ASSIGN_OR_RETURN(const assignment::Assignment assignment,
                             assignment::SolveAssignment(cost));
    for (int i = 0; i < n; ++i) {
      const int j = assignment.row_to_col[i];
      if (j < 0 || j >= m || iou(i, j) < options_.min_iou) continue;
      observation_track[j] = i;
      track_matched[i] = true;
    }
  }

  std::vector<ActiveTrack> still_active;
  still_active.reserve(active_.size() + observations.size());
  for (int j = 0; j < m; ++j) {
    if (observation_track[j] < 0) continue;
    active_[observation_track[j]].track.observations.push_back(std::move(observations[j]));
    ++frame_stats.matched;
  }
  for (int i = 0; i < n; ++i) {
    ActiveTrack& active = active_[i];
    active.missed = track_matched[i] ? 0 : active.missed + 1;
    if (active.missed > options_.max_missed_frames) {
      ended_.push_back(std::move(active.track));
      ++frame_stats.ended;
    } else {
      still_active.push_back(std::move(active));
    }
  }
  active_ = std::move(still_active);
  for (int j = 0; j < m; ++j) {
    if (observation_track[j] >= 0) continue;
    StartTrack(std::move(observations[j]));
    ++frame_stats.started;
  }

  ++stats_.frames;
  stats_.observations += frame_stats.observations;
  stats_.observations_without_points += frame_stats.observations_without_points;
  stats_.matches += frame_stats.matched;
  stats_.per_frame.push_back(frame_stats);
  return absl::OkStatus();
}

std::vector<Track> FrameTracker::Finish() {
  std::vector<Track> tracks = std::move(ended_);
  ended_.clear();
  for (ActiveTrack& active : active_) tracks.push_back(std::move(active.track));
  active_.clear();
  std::sort(tracks.begin(), tracks.end(),
            [](const Track& a, const Track& b) { return a.id < b.id; });
  return tracks;
}

}  // namespace orchard::tracking
