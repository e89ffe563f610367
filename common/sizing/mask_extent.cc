#include "sizing/mask_extent.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace orchard::sizing {
namespace {

Eigen::Vector2d Normalized(const geometry::CameraModel& camera, double u, double v) {
  return geometry::Undistort(camera, {(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy});
}

double Percentile(std::vector<double> values, double q) {
  std::sort(values.begin(), values.end());
  const double position = q * (values.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(position));
  const size_t hi = std::min(values.size() - 1, lo + 1);
  return values[lo] + (position - lo) * (values[hi] - values[lo]);
}

// Standard normal quantile, by bisection on the CDF.
double NormalQuantile(double q) {
  double lo = -8.0, hi = 8.0;
  for (int i = 0; i < 60; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < q ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::optional<double> MaskDiameter(const fusion::Observation& observation,
                                   const geometry::CameraModel& camera,
                                   const SizingOptions& options) {
  const cv::Rect& box = observation.box;
  const int margin = options.mask_border_margin_px;
  if (!(observation.depth_m > 0.0) || observation.area_px < options.mask_min_area_px ||
      box.width <= 0 || box.height <= 0 || box.x < margin || box.y < margin ||
      box.x + box.width > camera.width - margin || box.y + box.height > camera.height - margin) {
    return std::nullopt;
  }
  const Eigen::Vector2d& c = observation.pixel_centroid;
  const Eigen::Vector2d n0 = Normalized(camera, c.x(), c.y());
  const double width =
      (Normalized(camera, box.x + box.width - 0.5, c.y()) - Normalized(camera, box.x - 0.5, c.y()))
          .norm() /
      std::sqrt(1.0 + n0.x() * n0.x());
  const double height =
      (Normalized(camera, c.x(), box.y + box.height - 0.5) - Normalized(camera, c.x(), box.y - 0.5))
          .norm() /
      std::sqrt(1.0 + n0.y() * n0.y());
  const double extent = std::max(width, height);
  // d = extent * (depth + k d / 2)  =>  d = extent * depth / (1 - k extent / 2).
  const double denominator = 1.0 - 0.5 * options.center_offset_factor * extent;
  if (denominator <= 0.1) return std::nullopt;
  return extent * observation.depth_m / denominator;
}

MaskEstimate EstimateFromMasks(const std::vector<fusion::Observation>& observations,
                               const geometry::CameraModel& camera, const SizingOptions& options) {
  MaskEstimate estimate;
  std::vector<double> depths;
  for (const fusion::Observation& o : observations) {
    const std::optional<double> d = MaskDiameter(o, camera, options);
    if (!d) continue;
    estimate.per_observation_m.push_back(*d);
    depths.push_back(o.depth_m);
  }
  estimate.observations = static_cast<int>(estimate.per_observation_m.size());
  if (estimate.observations == 0) {
    estimate.failure = "no usable mask";
    return estimate;
  }
  const std::vector<double>& values = estimate.per_observation_m;
  const double focal = std::sqrt(camera.fx * camera.fy);
  const double noise_m =
      std::sqrt(2.0) * options.mask_boundary_noise_px * Percentile(depths, 0.5) / focal;
  const double q = std::clamp(options.mask_percentile, 0.01, 0.99);
  estimate.diameter_m = Percentile(values, options.mask_percentile) - NormalQuantile(q) * noise_m;
  double spread = 0.0;
  if (estimate.observations >= 3) {
    std::mt19937_64 rng(options.seed);
    std::uniform_int_distribution<size_t> pick(0, values.size() - 1);
    std::vector<double> sample(values.size());
    double sum = 0.0, sum2 = 0.0;
    for (int b = 0; b < options.bootstrap_samples; ++b) {
      for (double& s : sample) s = values[pick(rng)];
      const double p = Percentile(sample, options.mask_percentile);
      sum += p;
      sum2 += p * p;
    }
    const double n = options.bootstrap_samples;
    spread = std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)));
  } else {
    spread = options.mask_few_observations_relative_sigma * estimate.diameter_m;
  }
  estimate.sigma_m = std::hypot(spread, noise_m);
  if (estimate.diameter_m < options.min_diameter_m ||
      estimate.diameter_m > options.max_diameter_m) {
    estimate.failure = "diameter out of range";
    return estimate;
  }
  estimate.valid = true;
  return estimate;
}

}  // namespace orchard::sizing
