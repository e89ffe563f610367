#include "sizing/one_sphere.h"

#include <algorithm>
#include <cmath>

#include "absl/strings/str_format.h"

namespace orchard::sizing {
namespace {

double ShareOnSphere(const std::vector<Eigen::Vector3d>& points, const SphereFit& fit,
                     double tolerance_m) {
  if (points.empty()) return 0.0;
  const double r = 0.5 * fit.diameter_m;
  const auto on = std::count_if(points.begin(), points.end(), [&](const Eigen::Vector3d& p) {
    return std::abs((p - fit.center).norm() - r) <= tolerance_m;
  });
  return static_cast<double>(on) / static_cast<double>(points.size());
}

}  // namespace

OneSphereResult TestOneSphere(const std::vector<Eigen::Vector3d>& a,
                              const std::vector<Eigen::Vector3d>& b, const OneSphereLimits& limits,
                              const SizingOptions& options) {
  OneSphereResult result;
  const size_t least = static_cast<size_t>(std::max(4, options.min_points_sphere / 2));
  if (a.size() < least || b.size() < least) {
    result.reason = absl::StrFormat("fewer than %d points in a set", least);
    return result;
  }
  SizingOptions fit_options = options;
  fit_options.max_diameter_m = std::min(options.max_diameter_m, limits.max_diameter_m);
  if (!(fit_options.max_diameter_m > fit_options.min_diameter_m)) {
    result.reason = "diameter limit below the smallest fruit";
    return result;
  }
  std::vector<Eigen::Vector3d> both = a;
  both.insert(both.end(), b.begin(), b.end());
  result.fit = FitSphere(both, fit_options);
  if (!result.fit.valid) {
    result.reason = "no sphere: " + result.fit.failure;
    return result;
  }
  result.share_a = ShareOnSphere(a, result.fit, options.ransac_threshold_m);
  result.share_b = ShareOnSphere(b, result.fit, options.ransac_threshold_m);
  if (result.fit.rms_m > limits.max_rms_m) {
    result.reason = absl::StrFormat("rms %.4f m above %.4f m", result.fit.rms_m, limits.max_rms_m);
  } else if (std::min(result.share_a, result.share_b) < limits.min_inlier_fraction) {
    result.reason =
        absl::StrFormat("%.2f / %.2f of the sets on the sphere", result.share_a, result.share_b);
  } else {
    result.one = true;
  }
  return result;
}

}  // namespace orchard::sizing
