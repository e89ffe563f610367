#include "sizing/size_estimate.h"

#include <cmath>
#include <cstring>
#include <random>
#include <unordered_map>
#include <unordered_set>

#include "base/status_macros.h"
#include "sizing/mask_extent.h"
#include "sizing/sphere_fit.h"

namespace orchard::sizing {
namespace {

struct PointKey {
  uint32_t x, y, z;
  bool operator==(const PointKey& o) const { return x == o.x && y == o.y && z == o.z; }
};
struct PointKeyHash {
  size_t operator()(const PointKey& k) const {
    return (static_cast<size_t>(k.x) * 73856093u) ^ (static_cast<size_t>(k.y) * 19349663u) ^
           (static_cast<size_t>(k.z) * 83492791u);
  }
};

PointKey KeyOf(const Eigen::Vector3f& p) {
  PointKey key;
  std::memcpy(&key.x, &p.x(), 4);
  std::memcpy(&key.y, &p.y(), 4);
  std::memcpy(&key.z, &p.z(), 4);
  return key;
}

// Overlapping accumulation windows put the same LiDAR point into several observations.
std::vector<Eigen::Vector3d> DistinctPoints(const std::vector<fusion::Observation>& observations,
                                            const SizingOptions& options) {
  std::unordered_set<PointKey, PointKeyHash> seen;
  std::vector<Eigen::Vector3d> points;
  for (const fusion::Observation& o : observations) {
    for (const Eigen::Vector3f& p : o.points_map) {
      if (!p.allFinite() || !seen.insert(KeyOf(p)).second) continue;
      points.push_back(p.cast<double>());
    }
  }
  if (static_cast<int>(points.size()) > options.max_points) {
    std::mt19937_64 rng(options.seed);
    std::shuffle(points.begin(), points.end(), rng);
    points.resize(options.max_points);
  }
  return points;
}

std::optional<Eigen::Vector3d> MeanViewingRay(const std::vector<fusion::Observation>& observations,
                                              const std::vector<fusion::CameraView>& views) {
  std::unordered_map<int64_t, const fusion::CameraView*> by_frame;
  for (const fusion::CameraView& v : views) by_frame.emplace(v.frame, &v);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const fusion::Observation& o : observations) {
    const auto it = by_frame.find(o.frame);
    if (it == by_frame.end() || !o.HasPoints()) continue;
    const Eigen::Vector3d ray = o.centroid_map - it->second->map_from_camera.translation();
    if (ray.norm() > 1e-6) sum += ray.normalized();
  }
  if (sum.norm() < 1e-6) return std::nullopt;
  return sum.normalized();
}

}  // namespace

absl::StatusOr<SizeEstimate> EstimateSize(const std::vector<fusion::Observation>& observations,
                                          const geometry::CameraModel& camera,
                                          const SizingOptions& options,
                                          const std::vector<fusion::CameraView>& views) {
  ORCHARD_RETURN_IF_ERROR(options.Validate());
  ORCHARD_RETURN_IF_ERROR(camera.Validate());
  SizeEstimate estimate;
  const std::vector<Eigen::Vector3d> points = DistinctPoints(observations, options);
  estimate.points = static_cast<int>(points.size());

  const SphereFit sphere = FitSphere(points, options);
  estimate.sphere_inliers = sphere.inliers;
  if (sphere.valid) {
    estimate.sphere_diameter_m = sphere.diameter_m;
    estimate.sphere_sigma_m = std::max(sphere.diameter_sigma_m, 1e-4);
    estimate.sphere_center_map = sphere.center;
    estimate.sphere_rms_m = sphere.rms_m;
  }
  const MaskEstimate mask = EstimateFromMasks(observations, camera, options);
  estimate.mask_observations = mask.observations;
  if (mask.valid) {
    estimate.mask_diameter_m = mask.diameter_m;
    estimate.mask_sigma_m = std::max(mask.sigma_m, 1e-4);
  }

  if (sphere.valid && mask.valid) {
    const double sa = *estimate.sphere_sigma_m, sb = *estimate.mask_sigma_m;
    const double gap = std::abs(sphere.diameter_m - mask.diameter_m);
    estimate.consistent = gap <= options.consistency_sigmas * std::hypot(sa, sb);
    if (estimate.consistent) {
      const double wa = 1.0 / (sa * sa), wb = 1.0 / (sb * sb);
      estimate.diameter_m = (wa * sphere.diameter_m + wb * mask.diameter_m) / (wa + wb);
      estimate.sigma_m = 1.0 / std::sqrt(wa + wb);
      estimate.method = "combined";
    } else {
      estimate.diameter_m = mask.diameter_m;
      estimate.sigma_m = std::max(sb, 0.5 * gap);
      estimate.method = "mask_extent";
    }
  } else if (mask.valid) {
    estimate.diameter_m = mask.diameter_m;
    estimate.sigma_m = estimate.mask_sigma_m;
    estimate.method = "mask_extent";
  } else if (sphere.valid) {
    estimate.diameter_m = sphere.diameter_m;
    estimate.sigma_m = estimate.sphere_sigma_m;
    estimate.method = "sphere_fit";
  }

  const bool sphere_used = estimate.method == "sphere_fit" || estimate.method == "combined";
  if (sphere_used && sphere.diameter_sigma_m <= options.max_center_sigma_m) {
    estimate.center_map = sphere.center;
    estimate.center_method = "sphere_center";
  } else if (!points.empty()) {
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (const Eigen::Vector3d& p : points) centroid += p;
    centroid /= static_cast<double>(points.size());
    const std::optional<Eigen::Vector3d> ray = MeanViewingRay(observations, views);
    if (ray && estimate.diameter_m) {
      estimate.center_map =
          centroid + options.center_offset_factor * 0.5 * *estimate.diameter_m * *ray;
      estimate.center_method = "pushed_centroid";
    } else {
      estimate.center_map = centroid;
      estimate.center_method = "centroid";
    }
  }
  return estimate;
}

}  // namespace orchard::sizing
