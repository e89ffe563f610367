#include "tracking/reidentify.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <numeric>
#include <optional>
#include <thread>
#include <unordered_map>
#include <utility>

#include "absl/strings/str_cat.h"
#include "base/status_macros.h"

namespace orchard::tracking {
namespace {

std::vector<Eigen::Vector3f> PooledPoints(const Track& track, int max_points) {
  const int total = TotalPoints(track);
  const int stride = std::max(1, (total + max_points - 1) / max_points);
  std::vector<Eigen::Vector3f> points;
  points.reserve(total / stride + 1);
  int k = 0;
  for (const fusion::Observation& o : track.observations) {
    for (const Eigen::Vector3f& p : o.points_map) {
      if (k++ % stride == 0) points.push_back(p);
    }
  }
  return points;
}

// The `count` frames of `frames` nearest in time to any frame of `others` (both sorted).
std::vector<int64_t> NearestFrames(const std::vector<int64_t>& frames,
                                   const std::vector<int64_t>& others, int count) {
  std::vector<std::pair<int64_t, int64_t>> by_gap;  // (gap, frame)
  by_gap.reserve(frames.size());
  for (int64_t f : frames) {
    const auto it = std::lower_bound(others.begin(), others.end(), f);
    int64_t gap = INT64_MAX;
    if (it != others.end()) gap = *it - f;
    if (it != others.begin()) gap = std::min(gap, f - *std::prev(it));
    by_gap.emplace_back(gap, f);
  }
  const size_t keep = std::min(by_gap.size(), static_cast<size_t>(count));
  std::partial_sort(by_gap.begin(), by_gap.begin() + keep, by_gap.end());
  std::vector<int64_t> nearest;
  for (size_t i = 0; i < keep; ++i) nearest.push_back(by_gap[i].second);
  return nearest;
}

// The mean IoU of two tracks' footprints over those of `frames` that have a view, skipping views
// where both are empty; `footprints(view, frame)` gives the pair there.
template <typename Footprints>
std::optional<double> MeanIoU(absl::Span<const fusion::CameraView> views,
                              const std::vector<int64_t>& frames, const Footprints& footprints) {
  double sum = 0.0;
  int count = 0;
  for (int64_t frame : frames) {
    const fusion::CameraView* view = FindView(views, frame);
    if (view == nullptr) continue;
    const auto [a, b] = footprints(*view, frame);
    if (a.empty() && b.empty()) continue;
    sum += MaskIoU(a.box, a.mask, a.area_px, b.box, b.mask, b.area_px);
    ++count;
  }
  if (count == 0) return std::nullopt;
  return sum / count;
}

// The axis-aligned box (map frame) holding every pooled point of a track.
struct Bounds {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();
};

Bounds BoundsOf(const std::vector<Eigen::Vector3f>& points) {
  Bounds b;
  if (points.empty()) return b;
  b.lo = b.hi = points.front().cast<double>();
  for (const Eigen::Vector3f& p : points) {
    b.lo = b.lo.cwiseMin(p.cast<double>());
    b.hi = b.hi.cwiseMax(p.cast<double>());
  }
  return b;
}

// A pixel rectangle holding the footprint of any points inside `b`, or nullopt when none is
// known (a corner behind the camera or far outside the image). The image of a box under a
// pinhole is the hull of its corners' images; the footprint grows beyond its points by its hull
// radius, at most a quarter of its width with the spacing estimated from the points (else
// max_splat_radius_px), plus rounding; 5 % of the width more for a lens's distortion.
std::optional<cv::Rect2d> FootprintBound(const geometry::CameraModel& camera,
                                         const geometry::Pose& camera_from_map, const Bounds& b,
                                         const FootprintOptions& fp) {
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d corner((k & 1) ? b.hi.x() : b.lo.x(), (k & 2) ? b.hi.y() : b.lo.y(),
                                 (k & 4) ? b.hi.z() : b.lo.z());
    const Eigen::Vector3d p = camera_from_map * corner;
    if (p.z() < fp.min_depth_m) return std::nullopt;
    const std::optional<Eigen::Vector2d> pixel = geometry::Project(camera, p);
    if (!pixel || std::abs(pixel->x() - 0.5 * camera.width) > 1.5 * camera.width ||
        std::abs(pixel->y() - 0.5 * camera.height) > 1.5 * camera.height) {
      return std::nullopt;
    }
    x0 = std::min(x0, pixel->x());
    y0 = std::min(y0, pixel->y());
    x1 = std::max(x1, pixel->x());
    y1 = std::max(y1, pixel->y());
  }
  const double width = std::max(x1 - x0, y1 - y0);
  const bool hull_bound = fp.mode == FootprintMode::kConvexHull && fp.point_spacing_m == 0.0;
  const double grow = hull_bound ? std::clamp(fp.hull_grow_scale * width, fp.min_splat_radius_px,
                                              fp.max_splat_radius_px)
                                 : fp.max_splat_radius_px;
  const double margin = grow + 2.0 + 0.05 * width;
  return cv::Rect2d(x0 - margin, y0 - margin, x1 - x0 + 2 * margin, y1 - y0 + 2 * margin);
}

// Whether the footprints of the two tracks may touch in some chosen view.
bool MayOverlap(const geometry::CameraModel& camera, absl::Span<const fusion::CameraView> views,
                const std::vector<int64_t>& frames, const Bounds& a, const Bounds& b,
                const FootprintOptions& fp) {
  for (int64_t frame : frames) {
    const fusion::CameraView* view = FindView(views, frame);
    if (view == nullptr) continue;
    const geometry::Pose camera_from_map = view->map_from_camera.inverse();
    const std::optional<cv::Rect2d> ra = FootprintBound(camera, camera_from_map, a, fp);
    const std::optional<cv::Rect2d> rb = FootprintBound(camera, camera_from_map, b, fp);
    if (!ra || !rb || (*ra & *rb).area() > 0.0) return true;
  }
  return false;
}

std::vector<int64_t> ChosenFrames(const std::vector<int64_t>& frames_a,
                                  const std::vector<int64_t>& frames_b, int per_side) {
  std::vector<int64_t> chosen = NearestFrames(frames_a, frames_b, per_side);
  const std::vector<int64_t> from_b = NearestFrames(frames_b, frames_a, per_side);
  chosen.insert(chosen.end(), from_b.begin(), from_b.end());
  std::sort(chosen.begin(), chosen.end());
  chosen.erase(std::unique(chosen.begin(), chosen.end()), chosen.end());
  return chosen;
}

// Neighbour pairs (i < j) within `radius`, from a hash grid of cell size `radius`.
std::vector<std::pair<int, int>> NeighbourPairs(
    const std::vector<std::optional<Eigen::Vector3d>>& positions, double radius) {
  auto cell_of = [radius](const Eigen::Vector3d& p) {
    return Eigen::Vector3i(static_cast<int>(std::floor(p.x() / radius)),
                           static_cast<int>(std::floor(p.y() / radius)),
                           static_cast<int>(std::floor(p.z() / radius)));
  };
  auto key_of = [](const Eigen::Vector3i& c) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(c.x())) * 73856093ULL) ^
           (static_cast<uint64_t>(static_cast<uint32_t>(c.y())) * 19349663ULL << 21) ^
           (static_cast<uint64_t>(static_cast<uint32_t>(c.z())) * 83492791ULL << 42);
  };
  struct Cell {
    Eigen::Vector3i index;
    std::vector<int> members;
  };
  std::unordered_map<uint64_t, std::vector<Cell>> grid;
  auto find_cell = [&](const Eigen::Vector3i& index) -> Cell* {
    const auto it = grid.find(key_of(index));
    if (it == grid.end()) return nullptr;
    for (Cell& cell : it->second) {
      if (cell.index == index) return &cell;
    }
    return nullptr;
  };

  std::vector<std::pair<int, int>> pairs;
  const double radius2 = radius * radius;
  for (int i = 0; i < static_cast<int>(positions.size()); ++i) {
    if (!positions[i]) continue;
    const Eigen::Vector3i center = cell_of(*positions[i]);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const Cell* cell = find_cell(center + Eigen::Vector3i(dx, dy, dz));
          if (cell == nullptr) continue;
          for (int j : cell->members) {
            if ((*positions[i] - *positions[j]).squaredNorm() <= radius2) {
              pairs.emplace_back(j, i);
            }
          }
        }
      }
    }
    Cell* cell = find_cell(center);
    if (cell == nullptr) {
      grid[key_of(center)].push_back({center, {i}});
    } else {
      cell->members.push_back(i);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

int FindRoot(std::vector<int>& parent, int i) {
  while (parent[i] != i) {
    parent[i] = parent[parent[i]];
    i = parent[i];
  }
  return i;
}

std::vector<int64_t> MergedFrames(const std::vector<int64_t>& a, const std::vector<int64_t>& b) {
  std::vector<int64_t> merged;
  merged.reserve(a.size() + b.size());
  std::merge(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(merged));
  return merged;
}

}  // namespace

absl::Status ReidOptions::Validate() const {
  if (!(max_distance_m > 0.0) || !std::isfinite(max_distance_m)) {
    return absl::InvalidArgumentError("re-id max_distance_m must be positive and finite");
  }
  if (!(min_iou >= 0.0 && min_iou < 1.0)) {
    return absl::InvalidArgumentError("re-id min_iou must be in [0, 1)");
  }
  if (!(max_lateral_m >= 0.0 && max_lateral_m <= 1.0)) {
    return absl::InvalidArgumentError("re-id max_lateral_m must be in [0, 1] m");
  }
  if (lateral_max_observations < 0) {
    return absl::InvalidArgumentError("re-id lateral_max_observations must be >= 0");
  }
  if (threads < 1) return absl::InvalidArgumentError("re-id threads must be >= 1");
  if (views_per_side < 1) return absl::InvalidArgumentError("re-id views_per_side must be >= 1");
  if (max_points_per_track < 1) {
    return absl::InvalidArgumentError("re-id max_points_per_track must be >= 1");
  }
  return footprint.Validate();
}

std::optional<double> ReidIoU(const geometry::CameraModel& camera,
                              absl::Span<const fusion::CameraView> views, const Track& a,
                              const Track& b, const ReidOptions& options) {
  const std::vector<int64_t> frames =
      ChosenFrames(FrameSet(a), FrameSet(b), options.views_per_side);
  const std::vector<Eigen::Vector3f> points_a = PooledPoints(a, options.max_points_per_track);
  const std::vector<Eigen::Vector3f> points_b = PooledPoints(b, options.max_points_per_track);
  return MeanIoU(views, frames, [&](const fusion::CameraView& view, int64_t) {
    return std::make_pair(
        ProjectFootprint(camera, view.map_from_camera, points_a, options.footprint),
        ProjectFootprint(camera, view.map_from_camera, points_b, options.footprint));
  });
}

absl::StatusOr<ReidResult> Reidentify(const geometry::CameraModel& camera,
                                      absl::Span<const fusion::CameraView> views,
                                      std::vector<Track> tracks, const ReidOptions& options,
                                      absl::Span<const Eigen::Vector3d> positions) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  ORCHARD_RETURN_IF_ERROR(camera.Validate());
  if (!positions.empty() && positions.size() != tracks.size()) {
    return absl::InvalidArgumentError(
        absl::StrCat("re-id got ", positions.size(), " positions for ", tracks.size(), " tracks"));
  }
  for (size_t k = 1; k < views.size(); ++k) {
    if (views[k].frame <= views[k - 1].frame) {
      return absl::InvalidArgumentError("re-id views must be sorted by frame, without repeats");
    }
  }
  ReidResult result;
  ReidReport& report = result.report;
  const int n = static_cast<int>(tracks.size());
  report.tracks_in = n;
  if (!options.enabled || n < 2) {
    result.tracks = std::move(tracks);
    report.tracks_out = static_cast<int64_t>(result.tracks.size());
    return result;
  }

  std::vector<std::optional<Eigen::Vector3d>> track_positions(n);
  std::vector<std::vector<int64_t>> frames(n);
  for (int i = 0; i < n; ++i) {
    track_positions[i] =
        positions.empty() ? MeanCentroid(tracks[i]) : std::optional<Eigen::Vector3d>(positions[i]);
    if (!track_positions[i] || TotalPoints(tracks[i]) == 0) {
      track_positions[i].reset();
      ++report.tracks_without_position;
    }
    frames[i] = FrameSet(tracks[i]);
  }

  // Condition (2) first (cheap), then condition (1) by projection.
  struct Candidate {
    int a = 0;
    int b = 0;
    double iou = 0.0;
  };
  std::vector<std::vector<Eigen::Vector3f>> points(n);
  std::vector<Bounds> bounds(n);
  for (int i = 0; i < n; ++i) {
    if (!track_positions[i]) continue;
    points[i] = PooledPoints(tracks[i], options.max_points_per_track);
    bounds[i] = BoundsOf(points[i]);
  }
  std::vector<std::pair<int, int>> tested;
  for (const auto& [a, b] : NeighbourPairs(track_positions, options.max_distance_m)) {
    ++report.pairs_within_distance;
    if (!DisjointFrames(frames[a], frames[b])) {
      ++report.pairs_sharing_frames;
      continue;
    }
    tested.emplace_back(a, b);
  }
  report.pairs_tested = static_cast<int64_t>(tested.size());
  // The chosen views of every pair the bounds cannot rule out, then each track's footprint once
  // per view it is needed in, then condition (1) from those.
  std::vector<std::vector<int64_t>> chosen(tested.size());
  std::vector<std::vector<int64_t>> needed(n);
  for (size_t k = 0; k < tested.size(); ++k) {
    const auto [a, b] = tested[k];
    chosen[k] = ChosenFrames(frames[a], frames[b], options.views_per_side);
    if (options.prune_by_bounds &&
        !MayOverlap(camera, views, chosen[k], bounds[a], bounds[b], options.footprint)) {
      ++report.pairs_pruned;
      chosen[k].clear();
      continue;
    }
    needed[a].insert(needed[a].end(), chosen[k].begin(), chosen[k].end());
    needed[b].insert(needed[b].end(), chosen[k].begin(), chosen[k].end());
  }
  std::vector<std::vector<ProjectedMask>> footprints(n);
  auto project = [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      std::vector<int64_t>& f = needed[i];
      std::sort(f.begin(), f.end());
      f.erase(std::unique(f.begin(), f.end()), f.end());
      footprints[i].resize(f.size());
      for (size_t j = 0; j < f.size(); ++j) {
        if (const fusion::CameraView* view = FindView(views, f[j])) {
          footprints[i][j] =
              ProjectFootprint(camera, view->map_from_camera, points[i], options.footprint);
        }
      }
    }
  };
  auto footprint = [&](int track, int64_t frame) -> const ProjectedMask& {
    const std::vector<int64_t>& f = needed[track];
    return footprints[track][std::lower_bound(f.begin(), f.end(), frame) - f.begin()];
  };
  std::vector<std::optional<double>> ious(tested.size());
  auto score = [&](size_t begin, size_t end) {
    for (size_t k = begin; k < end; ++k) {
      const auto [a, b] = tested[k];
      ious[k] = MeanIoU(views, chosen[k], [&, a = a, b = b](const fusion::CameraView&, int64_t f) {
        return std::pair<const ProjectedMask&, const ProjectedMask&>(footprint(a, f),
                                                                     footprint(b, f));
      });
    }
  };
  auto in_parallel = [&](size_t size, const std::function<void(size_t, size_t)>& work) {
    const size_t workers = std::min<size_t>(std::max(1, options.threads), size / 32 + 1);
    std::vector<std::thread> threads;
    for (size_t w = 1; w < workers; ++w) {
      threads.emplace_back(work, size * w / workers, size * (w + 1) / workers);
    }
    work(0, size / workers);
    for (std::thread& t : threads) t.join();
  };
  in_parallel(static_cast<size_t>(n), project);
  in_parallel(tested.size(), score);
  std::vector<Candidate> candidates;
  for (size_t k = 0; k < tested.size(); ++k) {
    if (!ious[k] || *ious[k] <= options.min_iou) continue;
    ++report.pairs_above_iou;
    const auto [a, b] = tested[k];
    const size_t shorter = std::min(tracks[a].observations.size(), tracks[b].observations.size());
    if (options.max_lateral_m > 0.0 &&
        (options.lateral_max_observations == 0 ||
         shorter <= static_cast<size_t>(options.lateral_max_observations)) &&
        !WithinLateral(PairLateralOffsetM(camera, views, tracks[a], track_positions[a], tracks[b],
                                          track_positions[b]),
                       options.max_lateral_m)) {
      ++report.pairs_refused_lateral;
      continue;
    }
    candidates.push_back({tested[k].first, tested[k].second, *ious[k]});
  }
  std::stable_sort(candidates.begin(), candidates.end(),
                   [](const Candidate& x, const Candidate& y) { return x.iou > y.iou; });

  std::vector<int> parent(n);
  std::iota(parent.begin(), parent.end(), 0);
  std::vector<std::vector<int64_t>> root_frames = frames;
  std::vector<int64_t> root_id(n);
  for (int i = 0; i < n; ++i) root_id[i] = tracks[i].id;
  for (const Candidate& c : candidates) {
    int ra = FindRoot(parent, c.a);
    int rb = FindRoot(parent, c.b);
    if (ra == rb) continue;
    if (!DisjointFrames(root_frames[ra], root_frames[rb])) {
      ++report.merges_blocked_by_frames;
      continue;
    }
    if (root_id[rb] < root_id[ra]) std::swap(ra, rb);
    report.merged.emplace_back(root_id[ra], root_id[rb]);
    ++report.merges;
    parent[rb] = ra;
    root_frames[ra] = MergedFrames(root_frames[ra], root_frames[rb]);
    root_frames[rb].clear();
    root_frames[rb].shrink_to_fit();
  }

  std::vector<int> output_of_root(n, -1);
  for (int i = 0; i < n; ++i) {
    const int root = FindRoot(parent, i);
    if (output_of_root[root] < 0) {
      output_of_root[root] = static_cast<int>(result.tracks.size());
      result.tracks.emplace_back();
      result.tracks.back().id = root_id[root];
    }
    std::vector<fusion::Observation>& into = result.tracks[output_of_root[root]].observations;
    for (fusion::Observation& o : tracks[i].observations) into.push_back(std::move(o));
  }
  for (Track& track : result.tracks) {
    std::stable_sort(track.observations.begin(), track.observations.end(),
                     [](const fusion::Observation& x, const fusion::Observation& y) {
                       return x.frame < y.frame;
                     });
  }
  report.tracks_out = static_cast<int64_t>(result.tracks.size());
  return result;
}

}  // namespace orchard::tracking
