#include "fusion/fuse_frame.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <utility>

#include "absl/strings/str_cat.h"

namespace orchard::fusion {
namespace {

constexpr int kTilePx = 32;

// Projected points bucketed by image tile, for the per-box lookups.
struct TileIndex {
  int tiles_x = 0;
  int tiles_y = 0;
  std::vector<int> begin;  // tiles_x * tiles_y + 1 offsets into `order`
  std::vector<int> order;  // projected point indices
  std::vector<int> px;     // pixel column and row of each projected point
  std::vector<int> py;
};

TileIndex BuildTileIndex(const geometry::CameraModel& camera, const ProjectedPoints& projected) {
  TileIndex tiles;
  tiles.tiles_x = (camera.width + kTilePx - 1) / kTilePx;
  tiles.tiles_y = (camera.height + kTilePx - 1) / kTilePx;
  const int n = static_cast<int>(projected.size());
  tiles.px.resize(n);
  tiles.py.resize(n);
  std::vector<int> tile(n);
  tiles.begin.assign(tiles.tiles_x * tiles.tiles_y + 1, 0);
  for (int i = 0; i < n; ++i) {
    const int x =
        std::clamp(static_cast<int>(std::floor(projected.u[i] + 0.5f)), 0, camera.width - 1);
    const int y =
        std::clamp(static_cast<int>(std::floor(projected.v[i] + 0.5f)), 0, camera.height - 1);
    tiles.px[i] = x;
    tiles.py[i] = y;
    tile[i] = (y / kTilePx) * tiles.tiles_x + x / kTilePx;
    ++tiles.begin[tile[i] + 1];
  }
  std::partial_sum(tiles.begin.begin(), tiles.begin.end(), tiles.begin.begin());
  std::vector<int> fill(tiles.begin.begin(), tiles.begin.end() - 1);
  tiles.order.resize(n);
  for (int i = 0; i < n; ++i) tiles.order[fill[tile[i]]++] = i;
  return tiles;
}

// Projected point indices whose pixel is inside the instance mask.
std::vector<int> PointsInMask(const TileIndex& tiles, const segmentation::Instance& instance) {
  std::vector<int> inside;
  const cv::Rect& box = instance.box;
  if (box.width <= 0 || box.height <= 0) return inside;
  const int tx0 = std::max(0, box.x / kTilePx);
  const int ty0 = std::max(0, box.y / kTilePx);
  const int tx1 = std::min(tiles.tiles_x - 1, (box.x + box.width - 1) / kTilePx);
  const int ty1 = std::min(tiles.tiles_y - 1, (box.y + box.height - 1) / kTilePx);
  for (int ty = ty0; ty <= ty1; ++ty) {
    for (int tx = tx0; tx <= tx1; ++tx) {
      const int tile = ty * tiles.tiles_x + tx;
      for (int k = tiles.begin[tile]; k < tiles.begin[tile + 1]; ++k) {
        const int i = tiles.order[k];
        const int mx = tiles.px[i] - box.x;
        const int my = tiles.py[i] - box.y;
        if (mx < 0 || my < 0 || mx >= box.width || my >= box.height) continue;
        if (instance.mask.at<uint8_t>(my, mx) != 0) inside.push_back(i);
      }
    }
  }
  return inside;
}

// Drops the points farther than the tolerance behind the nearest point around their pixel.
std::vector<int> OcclusionFilter(const TileIndex& tiles, const ProjectedPoints& projected,
                                 const cv::Rect& box, const std::vector<int>& candidates,
                                 const FusionOptions& options) {
  const int cell = options.occlusion_cell_px;
  const int gw = (box.width + cell - 1) / cell;
  const int gh = (box.height + cell - 1) / cell;
  std::vector<float> nearest(static_cast<size_t>(gw) * gh, INFINITY);
  auto cell_of = [&](int i) {
    return std::pair<int, int>((tiles.px[i] - box.x) / cell, (tiles.py[i] - box.y) / cell);
  };
  for (int i : candidates) {
    const auto [cx, cy] = cell_of(i);
    float& d = nearest[cy * gw + cx];
    d = std::min(d, projected.depth[i]);
  }
  std::vector<int> kept;
  kept.reserve(candidates.size());
  const auto tolerance = static_cast<float>(options.occlusion_tolerance_m);
  for (int i : candidates) {
    const auto [cx, cy] = cell_of(i);
    float local = INFINITY;
    for (int y = std::max(0, cy - 1); y <= std::min(gh - 1, cy + 1); ++y) {
      for (int x = std::max(0, cx - 1); x <= std::min(gw - 1, cx + 1); ++x) {
        local = std::min(local, nearest[y * gw + x]);
      }
    }
    if (projected.depth[i] <= local + tolerance) kept.push_back(i);
  }
  return kept;
}

Eigen::Vector2d MaskPixelCentroid(const segmentation::Instance& instance) {
  double sx = 0.0, sy = 0.0;
  int64_t count = 0;
  for (int y = 0; y < instance.mask.rows; ++y) {
    const uint8_t* row = instance.mask.ptr<uint8_t>(y);
    for (int x = 0; x < instance.mask.cols; ++x) {
      if (row[x] == 0) continue;
      sx += x;
      sy += y;
      ++count;
    }
  }
  const cv::Rect& box = instance.box;
  if (count == 0) return {box.x + 0.5 * (box.width - 1), box.y + 0.5 * (box.height - 1)};
  return {box.x + sx / count, box.y + sy / count};
}

double Median(std::vector<float> values) {
  if (values.empty()) return 0.0;
  const size_t mid = values.size() / 2;
  std::nth_element(values.begin(), values.begin() + mid, values.end());
  const double upper = values[mid];
  if (values.size() % 2 == 1) return upper;
  const double lower = *std::max_element(values.begin(), values.begin() + mid);
  return 0.5 * (lower + upper);
}

absl::Status ValidateInstance(const geometry::CameraModel& camera,
                              const segmentation::Instance& instance, size_t index) {
  const cv::Rect image(0, 0, camera.width, camera.height);
  if ((instance.box & image) != instance.box) {
    return absl::InvalidArgumentError(
        absl::StrCat("instance ", index, " box is outside the image"));
  }
  if (instance.box.area() > 0 &&
      (instance.mask.type() != CV_8UC1 || instance.mask.size() != instance.box.size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("instance ", index, " mask must be CV_8UC1 of the box size"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::Status FusionOptions::Validate() const {
  if (!(window_s > 0.0) || !std::isfinite(window_s)) {
    return absl::InvalidArgumentError("window_s must be positive");
  }
  if (absl::Status status = projection().Validate(); !status.ok()) return status;
  if (!(depth_gap_m > 0.0) || !(max_cluster_depth_m > 0.0) || min_cluster_points < 1) {
    return absl::InvalidArgumentError(
        "depth gating needs depth_gap_m > 0, max_cluster_depth_m > 0, min_cluster_points >= 1");
  }
  if (!(min_cluster_fraction >= 0.0 && min_cluster_fraction <= 1.0)) {
    return absl::InvalidArgumentError("depth gating min_cluster_fraction must be in [0, 1]");
  }
  if (occlusion_cell_px < 1 || !(occlusion_tolerance_m > 0.0)) {
    return absl::InvalidArgumentError(
        "occlusion test needs occlusion_cell_px >= 1 and occlusion_tolerance_m > 0");
  }
  return absl::OkStatus();
}

ProjectionOptions FusionOptions::projection() const {
  ProjectionOptions p;
  p.min_depth_m = min_depth_m;
  p.max_depth_m = max_depth_m;
  return p;
}

size_t RequiredClusterPoints(size_t mask_points, const FusionOptions& options) {
  size_t required = static_cast<size_t>(options.min_cluster_points);
  if (options.min_cluster_fraction > 0.0) {
    const auto share = static_cast<size_t>(
        std::ceil(options.min_cluster_fraction * static_cast<double>(mask_points)));
    required = std::min(required, std::max<size_t>(1, share));
  }
  return required;
}

std::vector<int> NearestDepthCluster(const std::vector<float>& depths,
                                     const FusionOptions& options) {
  std::vector<int> order(depths.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return depths[a] < depths[b]; });

  const size_t required = RequiredClusterPoints(depths.size(), options);
  size_t best_begin = 0, best_end = 0;
  size_t largest_begin = 0, largest_end = 0;
  for (size_t begin = 0; begin < order.size();) {
    size_t end = begin + 1;
    while (end < order.size() &&
           depths[order[end]] - depths[order[end - 1]] <= options.depth_gap_m) {
      ++end;
    }
    if (end - begin >= required) {
      best_begin = begin;
      best_end = end;
      break;
    }
    if (end - begin > largest_end - largest_begin) {
      largest_begin = begin;
      largest_end = end;
    }
    begin = end;
  }
  if (best_end == 0) {
    best_begin = largest_begin;
    best_end = largest_end;
  }

  const double limit =
      best_end > best_begin ? depths[order[best_begin]] + options.max_cluster_depth_m : 0.0;
  std::vector<int> kept;
  for (size_t k = best_begin; k < best_end && depths[order[k]] <= limit; ++k) {
    kept.push_back(order[k]);
  }
  return kept;
}

absl::StatusOr<std::vector<Observation>> FuseFrame(
    const geometry::CameraModel& camera, const CameraView& view, const ProjectedPoints& projected,
    const PointCloudView& points, const std::vector<segmentation::Instance>& instances,
    const FusionOptions& options) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  if (absl::Status status = camera.Validate(); !status.ok()) return status;
  for (size_t i = 0; i < instances.size(); ++i) {
    if (absl::Status status = ValidateInstance(camera, instances[i], i); !status.ok()) {
      return status;
    }
  }
  for (size_t i = 0; i < projected.size(); ++i) {
    if (projected.index[i] >= points.size) {
      return absl::InvalidArgumentError("projected points do not match the point window");
    }
  }

  const TileIndex tiles = BuildTileIndex(camera, projected);
  std::vector<Observation> observations;
  observations.reserve(instances.size());
  for (size_t k = 0; k < instances.size(); ++k) {
    const segmentation::Instance& instance = instances[k];
    Observation obs;
    obs.frame = view.frame;
    obs.stamp_s = view.stamp_s;
    obs.instance = static_cast<int>(k);
    obs.box = instance.box;
    obs.mask = instance.mask;
    obs.area_px = instance.area_px;
    obs.score = instance.score;
    obs.pixel_centroid = MaskPixelCentroid(instance);

    std::vector<int> selected = PointsInMask(tiles, instance);
    obs.points_in_mask = static_cast<int>(selected.size());
    if (options.occlusion_test) {
      selected = OcclusionFilter(tiles, projected, instance.box, selected, options);
    }
    if (options.depth_gating) {
      std::vector<float> depths(selected.size());
      for (size_t i = 0; i < selected.size(); ++i) depths[i] = projected.depth[selected[i]];
      std::vector<int> gated;
      for (int i : NearestDepthCluster(depths, options)) gated.push_back(selected[i]);
      selected = std::move(gated);
    }

    std::vector<float> depths;
    depths.reserve(selected.size());
    obs.points_map.reserve(selected.size());
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (int i : selected) {
      const uint32_t p = projected.index[i];
      obs.points_map.emplace_back(points.x[p], points.y[p], points.z[p]);
      sum += obs.points_map.back().cast<double>();
      depths.push_back(projected.depth[i]);
    }
    if (!selected.empty()) obs.centroid_map = sum / static_cast<double>(selected.size());
    obs.depth_m = Median(std::move(depths));
    observations.push_back(std::move(obs));
  }
  return observations;
}

absl::StatusOr<std::vector<Observation>> FuseFrame(
    const geometry::CameraModel& camera, const CameraView& view, const PointCloudView& points,
    const std::vector<segmentation::Instance>& instances, const FusionOptions& options) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  const ProjectedPoints projected =
      ProjectPoints(camera, view.map_from_camera.inverse(), points, options.projection());
  return FuseFrame(camera, view, projected, points, instances, options);
}

}  // namespace orchard::fusion
