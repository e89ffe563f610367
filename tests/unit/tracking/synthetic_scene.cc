#include "synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <random>

namespace orchard::tracking::testing {

geometry::CameraModel TestCamera() {
  geometry::CameraModel camera;
  camera.width = 640;
  camera.height = 480;
  camera.fx = 500.0;
  camera.fy = 500.0;
  camera.cx = 319.5;
  camera.cy = 239.5;
  camera.k1 = -0.05;
  camera.k2 = 0.01;
  return camera;
}

fusion::CameraView ViewAt(int64_t frame, double x0, double step) {
  fusion::CameraView view;
  view.frame = frame;
  view.stamp_s = 0.2 * static_cast<double>(frame);
  view.map_from_camera = geometry::Pose::Identity();
  view.map_from_camera.translation() = Eigen::Vector3d(x0 + step * frame, 0.0, 0.0);
  return view;
}

std::vector<Eigen::Vector3f> FacingPoints(const Sphere& sphere, const Eigen::Vector3d& eye,
                                          int surface_points) {
  std::vector<Eigen::Vector3f> points;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (int k = 0; k < surface_points; ++k) {
    const double z = 1.0 - 2.0 * (k + 0.5) / surface_points;
    const double r = std::sqrt(1.0 - z * z);
    const Eigen::Vector3d normal(r * std::cos(golden * k), r * std::sin(golden * k), z);
    const Eigen::Vector3d p = sphere.center + sphere.radius * normal;
    if (normal.dot(eye - p) > 0.0) points.push_back(p.cast<float>());
  }
  return points;
}

fusion::Observation Observe(const geometry::CameraModel& camera, const fusion::CameraView& view,
                            const Sphere& sphere, int surface_points) {
  fusion::Observation o;
  o.frame = view.frame;
  o.stamp_s = view.stamp_s;
  const Eigen::Vector3d c = view.map_from_camera.inverse() * sphere.center;
  if (c.z() <= sphere.radius) return o;
  // Pixel bounds from the silhouette's angular radius with a margin, then the exact ray test.
  const double half_angle = std::asin(std::min(1.0, sphere.radius / c.norm()));
  const std::optional<Eigen::Vector2d> centre = geometry::Project(camera, c);
  if (!centre) return o;
  const double u_c = centre->x();
  const double v_c = centre->y();
  const double r_px = 1.5 * camera.fx * std::tan(half_angle) + 4.0;
  const cv::Rect search(static_cast<int>(std::floor(u_c - r_px)),
                        static_cast<int>(std::floor(v_c - r_px)), static_cast<int>(2 * r_px + 2),
                        static_cast<int>(2 * r_px + 2));
  const cv::Rect region = search & cv::Rect(0, 0, camera.width, camera.height);
  if (region.empty()) return o;
  cv::Mat full = cv::Mat::zeros(region.size(), CV_8UC1);
  for (int v = region.y; v < region.br().y; ++v) {
    for (int u = region.x; u < region.br().x; ++u) {
      const Eigen::Vector3d d = geometry::Unproject(camera, Eigen::Vector2d(u, v));
      const double along = c.dot(d);
      if (along > 0.0 && (c - along * d).squaredNorm() <= sphere.radius * sphere.radius) {
        full.at<uint8_t>(v - region.y, u - region.x) = 255;
      }
    }
  }
  const int area = cv::countNonZero(full);
  if (area == 0) return o;
  const cv::Rect inner = cv::boundingRect(full);
  o.box = inner + region.tl();
  o.mask = full(inner).clone();
  o.area_px = area;
  cv::Mat locations;
  cv::findNonZero(o.mask, locations);
  const cv::Scalar mean = cv::mean(locations);
  o.pixel_centroid = Eigen::Vector2d(mean[0] + o.box.x, mean[1] + o.box.y);
  if (surface_points > 0) {
    o.points_map = FacingPoints(sphere, view.map_from_camera.translation(), surface_points);
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3f& p : o.points_map) sum += p.cast<double>();
    o.centroid_map = sum / static_cast<double>(o.points_map.size());
    o.depth_m = (view.map_from_camera.inverse() * o.centroid_map).z();
    o.points_in_mask = static_cast<int>(o.points_map.size());
  }
  return o;
}

Walk MakeWalk(const geometry::CameraModel& camera, const std::vector<Sphere>& fruits, int frames,
              const std::function<bool(int fruit, int frame)>& detected, double x0, double step) {
  Walk walk;
  std::mt19937 rng(12345);
  for (int f = 0; f < frames; ++f) {
    const fusion::CameraView view = ViewAt(f, x0, step);
    walk.views.push_back(view);
    std::vector<fusion::Observation> observations;
    std::vector<int> truth;
    for (int k = 0; k < static_cast<int>(fruits.size()); ++k) {
      if (!detected(k, f)) continue;
      fusion::Observation o = Observe(camera, view, fruits[k]);
      if (o.area_px < 30) continue;
      observations.push_back(std::move(o));
      truth.push_back(k);
    }
    std::vector<int> order(observations.size());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), rng);
    std::vector<fusion::Observation> shuffled;
    std::vector<int> shuffled_truth;
    for (int k : order) {
      observations[k].instance = static_cast<int>(shuffled.size());
      shuffled.push_back(std::move(observations[k]));
      shuffled_truth.push_back(truth[k]);
    }
    walk.observations.push_back(std::move(shuffled));
    walk.truth.push_back(std::move(shuffled_truth));
  }
  return walk;
}

}  // namespace orchard::tracking::testing
