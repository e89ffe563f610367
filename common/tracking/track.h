#pragma once

// A track: the observations of one fruit linked across the frames of one session.

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "absl/types/span.h"
#include "fusion/observation.h"
#include "geometry/camera_model.h"

namespace orchard::tracking {

struct Track {
  int64_t id = 0;
  std::vector<fusion::Observation> observations;  // sorted by frame, at most one per frame

  bool empty() const { return observations.empty(); }
  int64_t first_frame() const { return observations.front().frame; }
  int64_t last_frame() const { return observations.back().frame; }
};

// Sorted frame numbers of the track's observations.
std::vector<int64_t> FrameSet(const Track& track);
// The most frames seen in one run of the track: successive seen frames at most `max_gap + 1`
// apart (0: consecutive frame numbers f, f+1, ...); 0 for an empty track.
int LongestConsecutiveRun(const Track& track, int max_gap = 0);
// Frames the detector missed inside the track: the frames of each gap of at most `max_fill`
// frames between two successive seen frames (0: none).
int MissedFrames(const Track& track, int max_fill);
// The longest run when those missed frames count as seen: the frames from a run's first to its
// last, across gaps of at most `max_fill` frames.
int LongestFilledRun(const Track& track, int max_fill);
// Mean of the centroids of the observations that have points; nullopt when none has.
std::optional<Eigen::Vector3d> MeanCentroid(const Track& track);
int TotalPoints(const Track& track);
// The view of `frame` in `views` (sorted by frame), or nullptr.
const fusion::CameraView* FindView(absl::Span<const fusion::CameraView> views, int64_t frame);
// The lateral offset, metres, between the mask of `o` and `fruit` projected into `view`:
// |pixel centroid - projection| x projected depth / fx; nullopt when the point is not in front
// of the camera.
std::optional<double> LateralOffsetM(const geometry::CameraModel& camera,
                                     const fusion::CameraView& view, const Eigen::Vector3d& fruit,
                                     const fusion::Observation& o);
// The median lateral offset, metres, between `seen`'s masks and `fruit` projected into their
// frames: |pixel centroid - projection| x projected depth / fx over `seen`'s observations with a
// view and the point in front of the camera; nullopt when there is none.
std::optional<double> MedianLateralOffsetM(const geometry::CameraModel& camera,
                                           absl::Span<const fusion::CameraView> views,
                                           const Track& seen, const Eigen::Vector3d& fruit);
// The identity check of two tracks of one fruit: MedianLateralOffsetM of the centre of the track
// with more observations with points, in the other's frames (a tie: a's centre in b's frames);
// nullopt without that centre or offset.
std::optional<double> PairLateralOffsetM(const geometry::CameraModel& camera,
                                         absl::Span<const fusion::CameraView> views, const Track& a,
                                         const std::optional<Eigen::Vector3d>& center_a,
                                         const Track& b,
                                         const std::optional<Eigen::Vector3d>& center_b);
// Whether an offset was found and is at most `max_m`.
inline bool WithinLateral(const std::optional<double>& offset_m, double max_m) {
  return offset_m && *offset_m <= max_m;
}
// Whether two sorted frame lists share no frame.
bool DisjointFrames(const std::vector<int64_t>& a, const std::vector<int64_t>& b);

}  // namespace orchard::tracking
