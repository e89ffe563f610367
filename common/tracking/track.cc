#include "tracking/track.h"

#include <algorithm>

namespace orchard::tracking {

const fusion::CameraView* FindView(absl::Span<const fusion::CameraView> views, int64_t frame) {
  const auto it =
      std::lower_bound(views.begin(), views.end(), frame,
                       [](const fusion::CameraView& v, int64_t f) { return v.frame < f; });
  return (it != views.end() && it->frame == frame) ? &*it : nullptr;
}

std::vector<int64_t> FrameSet(const Track& track) {
  std::vector<int64_t> frames;
  frames.reserve(track.observations.size());
  for (const fusion::Observation& o : track.observations) frames.push_back(o.frame);
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

namespace {

// A run: successive seen frames at most `max_gap + 1` apart.
struct Run {
  int seen = 0;        // frames seen in the run
  int64_t frames = 0;  // frames from the run's first to its last
};

std::vector<Run> Runs(const Track& track, int max_gap) {
  const std::vector<int64_t> frames = FrameSet(track);
  std::vector<Run> runs;
  size_t start = 0;
  for (size_t i = 0; i < frames.size(); ++i) {
    if (i > 0 && frames[i] - frames[i - 1] > max_gap + 1) start = i;
    if (start == i) runs.emplace_back();
    runs.back().seen = static_cast<int>(i - start + 1);
    runs.back().frames = frames[i] - frames[start] + 1;
  }
  return runs;
}

}  // namespace

int LongestConsecutiveRun(const Track& track, int max_gap) {
  int longest = 0;
  for (const Run& run : Runs(track, max_gap)) longest = std::max(longest, run.seen);
  return longest;
}

int MissedFrames(const Track& track, int max_fill) {
  int missed = 0;
  for (const Run& run : Runs(track, max_fill)) missed += static_cast<int>(run.frames) - run.seen;
  return missed;
}

int LongestFilledRun(const Track& track, int max_fill) {
  int64_t longest = 0;
  for (const Run& run : Runs(track, max_fill)) longest = std::max(longest, run.frames);
  return static_cast<int>(longest);
}

std::optional<Eigen::Vector3d> MeanCentroid(const Track& track) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int count = 0;
  for (const fusion::Observation& o : track.observations) {
    if (!o.HasPoints()) continue;
    sum += o.centroid_map;
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

int TotalPoints(const Track& track) {
  int total = 0;
  for (const fusion::Observation& o : track.observations) {
    total += static_cast<int>(o.points_map.size());
  }
  return total;
}

bool DisjointFrames(const std::vector<int64_t>& a, const std::vector<int64_t>& b) {
  auto i = a.begin();
  auto j = b.begin();
  while (i != a.end() && j != b.end()) {
    if (*i == *j) return false;
    if (*i < *j) {
      ++i;
    } else {
      ++j;
    }
  }
  return true;
}

std::optional<double> LateralOffsetM(const geometry::CameraModel& camera,
                                     const fusion::CameraView& view, const Eigen::Vector3d& fruit,
                                     const fusion::Observation& o) {
  if (!(camera.fx > 0.0)) return std::nullopt;
  const Eigen::Vector3d in_camera = view.map_from_camera.inverse() * fruit;
  const std::optional<Eigen::Vector2d> pixel = geometry::Project(camera, in_camera, 0.05);
  if (!pixel) return std::nullopt;
  return (*pixel - o.pixel_centroid).norm() * in_camera.z() / camera.fx;
}

std::optional<double> MedianLateralOffsetM(const geometry::CameraModel& camera,
                                           absl::Span<const fusion::CameraView> views,
                                           const Track& seen, const Eigen::Vector3d& fruit) {
  std::vector<double> offsets;
  for (const fusion::Observation& o : seen.observations) {
    const fusion::CameraView* view = FindView(views, o.frame);
    if (view == nullptr) continue;
    if (const std::optional<double> offset = LateralOffsetM(camera, *view, fruit, o)) {
      offsets.push_back(*offset);
    }
  }
  if (offsets.empty()) return std::nullopt;
  std::nth_element(offsets.begin(), offsets.begin() + offsets.size() / 2, offsets.end());
  return offsets[offsets.size() / 2];
}

std::optional<double> PairLateralOffsetM(const geometry::CameraModel& camera,
                                         absl::Span<const fusion::CameraView> views, const Track& a,
                                         const std::optional<Eigen::Vector3d>& center_a,
                                         const Track& b,
                                         const std::optional<Eigen::Vector3d>& center_b) {
  auto with_points = [](const Track& t) {
    return std::count_if(t.observations.begin(), t.observations.end(),
                         [](const fusion::Observation& o) { return o.HasPoints(); });
  };
  const bool a_better = with_points(a) >= with_points(b);
  const std::optional<Eigen::Vector3d>& fruit = a_better ? center_a : center_b;
  if (!fruit) return std::nullopt;
  return MedianLateralOffsetM(camera, views, a_better ? b : a, *fruit);
}

}  // namespace orchard::tracking
