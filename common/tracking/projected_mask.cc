#include "tracking/projected_mask.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "common/base/median.h"

namespace orchard::tracking {
namespace {

constexpr int kShiftBits = 4;
constexpr double kShiftScale = 1 << kShiftBits;

struct FieldOfView {
  double max_abs_x = 0.0;
  double max_abs_y = 0.0;
};

// Normalised-coordinate half-extent of the image, from its undistorted border samples.
FieldOfView FieldOfViewOf(const geometry::CameraModel& camera, double margin) {
  FieldOfView fov;
  const double right = camera.width - 0.5;
  const double bottom = camera.height - 0.5;
  const double us[] = {-0.5, 0.5 * right, right};
  const double vs[] = {-0.5, 0.5 * bottom, bottom};
  for (double u : us) {
    for (double v : vs) {
      const Eigen::Vector2d distorted((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy);
      const Eigen::Vector2d n = geometry::Undistort(camera, distorted);
      fov.max_abs_x = std::max(fov.max_abs_x, std::abs(n.x()));
      fov.max_abs_y = std::max(fov.max_abs_y, std::abs(n.y()));
    }
  }
  fov.max_abs_x *= margin;
  fov.max_abs_y *= margin;
  return fov;
}

cv::Point Shifted(const cv::Point2f& p, const cv::Point& origin) {
  return {static_cast<int>(std::lround((p.x - origin.x) * kShiftScale)),
          static_cast<int>(std::lround((p.y - origin.y) * kShiftScale))};
}

double SplatRadius(const geometry::CameraModel& camera, const FootprintOptions& options,
                   double scale, double spacing_m, double depth_m) {
  const double r = scale * camera.fx * spacing_m / depth_m;
  return std::clamp(r, options.min_splat_radius_px, options.max_splat_radius_px);
}

int CountInside(const cv::Mat& mask) { return mask.empty() ? 0 : cv::countNonZero(mask); }

}  // namespace

absl::Status FootprintOptions::Validate() const {
  if (!(point_spacing_m >= 0.0)) {
    return absl::InvalidArgumentError("footprint point_spacing_m must be >= 0");
  }
  if (!(splat_scale > 0.0) || !(hull_grow_scale >= 0.0)) {
    return absl::InvalidArgumentError("footprint splat_scale must be > 0 and hull_grow_scale >= 0");
  }
  if (!(min_splat_radius_px > 0.0) || !(max_splat_radius_px >= min_splat_radius_px)) {
    return absl::InvalidArgumentError(
        "footprint splat radii must satisfy 0 < min_splat_radius_px <= max_splat_radius_px");
  }
  if (!(min_depth_m > 0.0)) return absl::InvalidArgumentError("footprint min_depth_m must be > 0");
  if (!(fov_margin >= 1.0)) return absl::InvalidArgumentError("footprint fov_margin must be >= 1");
  return absl::OkStatus();
}

ProjectedMask ProjectFootprint(const geometry::CameraModel& camera,
                               const geometry::Pose& map_from_camera,
                               absl::Span<const Eigen::Vector3f> points_map,
                               const FootprintOptions& options) {
  ProjectedMask result;
  if (points_map.empty()) return result;

  const geometry::Pose camera_from_map = map_from_camera.inverse();
  const FieldOfView fov = FieldOfViewOf(camera, options.fov_margin);
  std::vector<cv::Point2f> pixels;
  std::vector<double> depths;
  pixels.reserve(points_map.size());
  depths.reserve(points_map.size());
  for (const Eigen::Vector3f& point : points_map) {
    const Eigen::Vector3d p = camera_from_map * point.cast<double>();
    if (p.z() < options.min_depth_m) continue;
    if (std::abs(p.x()) > fov.max_abs_x * p.z() || std::abs(p.y()) > fov.max_abs_y * p.z()) {
      continue;
    }
    const std::optional<Eigen::Vector2d> pixel = geometry::Project(camera, p);
    if (!pixel) continue;
    pixels.emplace_back(static_cast<float>(pixel->x()), static_cast<float>(pixel->y()));
    depths.push_back(p.z());
  }
  result.points_used = static_cast<int>(pixels.size());
  if (pixels.empty()) return result;

  std::vector<cv::Point2f> hull;
  cv::convexHull(pixels, hull);
  const double median_depth = UpperMedian(depths);
  double spacing_m = options.point_spacing_m;
  if (spacing_m == 0.0 && pixels.size() >= 3) {
    const double hull_area_px = cv::contourArea(hull);
    spacing_m =
        std::sqrt(hull_area_px / static_cast<double>(pixels.size())) * median_depth / camera.fx;
  }

  double max_radius = 0.0;
  std::vector<double> radii(pixels.size());
  for (size_t i = 0; i < pixels.size(); ++i) {
    radii[i] = SplatRadius(camera, options, options.splat_scale, spacing_m, depths[i]);
    max_radius = std::max(max_radius, radii[i]);
  }
  const double hull_radius =
      SplatRadius(camera, options, options.hull_grow_scale, spacing_m, median_depth);
  const double grow = options.mode == FootprintMode::kConvexHull ? hull_radius : max_radius;

  float min_x = pixels[0].x, max_x = pixels[0].x, min_y = pixels[0].y, max_y = pixels[0].y;
  for (const cv::Point2f& p : pixels) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const int x0 = static_cast<int>(std::floor(min_x - grow));
  const int y0 = static_cast<int>(std::floor(min_y - grow));
  const int x1 = static_cast<int>(std::ceil(max_x + grow)) + 1;
  const int y1 = static_cast<int>(std::ceil(max_y + grow)) + 1;
  const cv::Rect box =
      cv::Rect(x0, y0, x1 - x0, y1 - y0) & cv::Rect(0, 0, camera.width, camera.height);
  if (box.empty()) return result;

  cv::Mat mask = cv::Mat::zeros(box.size(), CV_8UC1);
  const cv::Point origin = box.tl();
  const cv::Scalar inside(255);
  if (options.mode == FootprintMode::kConvexHull) {
    std::vector<cv::Point> polygon;
    polygon.reserve(hull.size());
    for (const cv::Point2f& p : hull) polygon.push_back(Shifted(p, origin));
    cv::fillConvexPoly(mask, polygon, inside, cv::LINE_8, kShiftBits);
    const int radius = static_cast<int>(std::lround(hull_radius * kShiftScale));
    if (hull_radius >= 1.0) {
      cv::polylines(mask, polygon, /*isClosed=*/true, inside,
                    static_cast<int>(std::lround(2.0 * hull_radius)), cv::LINE_8, kShiftBits);
    }
    for (const cv::Point& vertex : polygon) {
      cv::circle(mask, vertex, radius, inside, cv::FILLED, cv::LINE_8, kShiftBits);
    }
  } else {
    for (size_t i = 0; i < pixels.size(); ++i) {
      const int radius = static_cast<int>(std::lround(radii[i] * kShiftScale));
      cv::circle(mask, Shifted(pixels[i], origin), radius, inside, cv::FILLED, cv::LINE_8,
                 kShiftBits);
    }
  }
  result.area_px = cv::countNonZero(mask);
  if (result.area_px == 0) return result;
  result.box = box;
  result.mask = std::move(mask);
  return result;
}

double MaskIoU(const cv::Rect& box_a, const cv::Mat& mask_a, int area_a, const cv::Rect& box_b,
               const cv::Mat& mask_b, int area_b) {
  const cv::Rect overlap = box_a & box_b;
  int intersection = 0;
  if (!overlap.empty() && !mask_a.empty() && !mask_b.empty()) {
    const int ax = overlap.x - box_a.x, ay = overlap.y - box_a.y;
    const int bx = overlap.x - box_b.x, by = overlap.y - box_b.y;
    const int width = std::min({overlap.width, mask_a.cols - ax, mask_b.cols - bx});
    const int height = std::min({overlap.height, mask_a.rows - ay, mask_b.rows - by});
    for (int r = 0; r < height; ++r) {
      const uint8_t* a = mask_a.ptr<uint8_t>(ay + r) + ax;
      const uint8_t* b = mask_b.ptr<uint8_t>(by + r) + bx;
      for (int c = 0; c < width; ++c) intersection += (a[c] != 0) & (b[c] != 0);
    }
  }
  const int union_px = area_a + area_b - intersection;
  return union_px > 0 ? static_cast<double>(intersection) / union_px : 0.0;
}

double MaskIoU(const cv::Rect& box_a, const cv::Mat& mask_a, const cv::Rect& box_b,
               const cv::Mat& mask_b) {
  if ((box_a & box_b).empty()) return 0.0;
  return MaskIoU(box_a, mask_a, CountInside(mask_a), box_b, mask_b, CountInside(mask_b));
}

}  // namespace orchard::tracking
