#include "tests/unit/localize/synthetic_scene.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include "common/base/status_macros.h"

namespace orchard::testing {
namespace {

constexpr double kWallZ = 2.2;

Eigen::Vector3d BodyPosition(const SceneOptions& o, double t) {
  return Eigen::Vector3d(o.speed_mps * t, 0.0, 0.0);
}

// Nearest hit along a ray from `origin` (unit `dir`): fruit index or -1 for the wall.
std::pair<int, double> CastRay(const SyntheticScene& s, const Eigen::Vector3d& origin,
                               const Eigen::Vector3d& dir) {
  int best = -1;
  double best_t = dir.z() > 1e-9 ? (kWallZ - origin.z()) / dir.z() : 1e9;
  for (size_t i = 0; i < s.fruits.size(); ++i) {
    const Eigen::Vector3d oc = origin - s.fruits[i].center;
    const double b = oc.dot(dir);
    const double c = oc.squaredNorm() - s.fruits[i].radius * s.fruits[i].radius;
    const double disc = b * b - c;
    if (disc < 0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 0 && t < best_t) {
      best_t = t;
      best = static_cast<int>(i);
    }
  }
  return {best, best_t};
}

}  // namespace

SyntheticScene MakeScene(const SceneOptions& o) {
  SyntheticScene s;
  s.camera.width = 640;
  s.camera.height = 480;
  s.camera.fx = s.camera.fy = 500;
  s.camera.cx = 319.5;
  s.camera.cy = 239.5;
  s.rig.camera = s.camera;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> ux(0.3, o.speed_mps * o.duration_s - 0.3);
  std::uniform_real_distribution<double> uy(-0.35, 0.35);
  std::uniform_real_distribution<double> uz(1.1, 1.6);
  std::uniform_real_distribution<double> ur(0.025, 0.04);
  while (static_cast<int>(s.fruits.size()) < o.fruits) {
    SceneFruit f{Eigen::Vector3d(ux(rng), uy(rng), uz(rng)), ur(rng)};
    bool apart = true;
    for (const SceneFruit& g : s.fruits) {
      if ((g.center - f.center).norm() < g.radius + f.radius + 0.12) apart = false;
    }
    if (apart) s.fruits.push_back(f);
  }
  for (double t = -0.2; t <= o.duration_s + 0.4; t += 0.1) {
    fusion::PoseSample p;
    p.stamp_s = 100.0 + t;
    p.map_from_body = geometry::Pose::Identity();
    p.map_from_body.translation() = BodyPosition(o, t);
    s.poses.push_back(p);
  }
  // LiDAR: a dense fan of rays (like 128 beams x columns) over the field of view, per scan.
  std::normal_distribution<float> noise(0.0f, static_cast<float>(o.range_noise_m));
  for (double t = 0.0; t + 0.1 <= o.duration_s + 0.2; t += 0.1) {
    fusion::LidarScan scan;
    scan.stamp_s = 100.0 + t;
    const Eigen::Vector3d origin = BodyPosition(o, t + 0.05);
    for (int row = 0; row < 128; ++row) {
      for (int col = 0; col < 256; ++col) {
        const double ax = -0.7 + 1.4 * col / 255.0 + 0.002 * (static_cast<int>(t * 10) % 5);
        const double ay = -0.55 + 1.1 * row / 127.0;
        const Eigen::Vector3d dir = Eigen::Vector3d(std::tan(ax), std::tan(ay), 1.0).normalized();
        auto [hit, range] = CastRay(s, origin, dir);
        (void)hit;
        const Eigen::Vector3d p = dir * (range + noise(rng));  // lidar frame = body frame
        scan.points.push_back(p.cast<float>());
        scan.time_offset_s.push_back(0.05f);
      }
    }
    s.scans.push_back(std::move(scan));
  }
  int64_t index = 0;
  std::mt19937 miss_rng(o.seed + 1);
  std::bernoulli_distribution missed(o.mask_miss_rate);
  for (double t = 0.2; t <= o.duration_s - 0.2; t += 1.0 / o.camera_rate_hz) {
    fusion::CameraFrame f;
    f.index = index++;
    f.stamp_s = 100.0 + t;
    f.bgr = cv::Mat(s.camera.height, s.camera.width, CV_8UC3, cv::Scalar(40, 90, 40));
    cv::Mat labels(s.camera.height, s.camera.width, CV_16UC1, cv::Scalar(0));
    const Eigen::Vector3d origin = BodyPosition(o, t);
    for (int v = 0; v < s.camera.height; ++v) {
      for (int u = 0; u < s.camera.width; ++u) {
        const Eigen::Vector3d dir = geometry::Unproject(s.camera, Eigen::Vector2d(u, v));
        auto [hit, range] = CastRay(s, origin, dir.normalized());
        (void)range;
        if (hit >= 0) labels.at<uint16_t>(v, u) = static_cast<uint16_t>(hit + 1);
      }
    }
    if (o.mask_miss_rate > 0.0) {
      for (size_t k = 0; k < s.fruits.size(); ++k) {
        if (missed(miss_rng)) labels.setTo(0, labels == static_cast<uint16_t>(k + 1));
      }
    }
    f.labels = labels;
    s.frames.push_back(std::move(f));
  }
  return s;
}

absl::Status Feed(const SyntheticScene& scene, localize::SessionLocalizer* localizer) {
  ORCHARD_RETURN_IF_ERROR(localizer->SetRig(scene.rig));
  // Merge by time: poses (stamped at their time), scans (delivered at their end), frames.
  std::multimap<double, std::function<absl::Status()>> events;
  for (const auto& p : scene.poses) {
    events.emplace(p.stamp_s, [&, p] { return localizer->AddPose(p); });
  }
  for (const auto& sc : scene.scans) {
    events.emplace(sc.stamp_s + 0.1, [&, sc] { return localizer->AddScan(sc); });
  }
  for (const auto& f : scene.frames) {
    events.emplace(f.stamp_s, [&, f] { return localizer->AddFrame(f); });
  }
  for (auto& [t, fn] : events) {
    (void)t;
    ORCHARD_RETURN_IF_ERROR(fn());
  }
  return absl::OkStatus();
}

}  // namespace orchard::testing
