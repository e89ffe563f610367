#include "geometry/georeference.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "common/base/median.h"

namespace orchard::geometry {
namespace {

double Extent(const std::vector<Eigen::Vector2d>& points) {
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : points) cov += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
  const Eigen::Vector2d axis = eig.eigenvectors().col(1);
  double lo = 0.0, hi = 0.0;
  for (const Eigen::Vector2d& p : points) {
    const double s = axis.dot(p - mean);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  return hi - lo;
}

}  // namespace

absl::Status GeoreferenceOptions::Validate() const {
  if (min_fixes < 3) return absl::InvalidArgumentError("georeference.min_fixes must be >= 3");
  if (!(min_extent_m >= 0.0)) {
    return absl::InvalidArgumentError("georeference.min_extent_m must be >= 0");
  }
  if (!(outlier_sigmas > 0.0)) {
    return absl::InvalidArgumentError("georeference.outlier_sigmas must be > 0");
  }
  if (!(min_sigma_m > 0.0))
    return absl::InvalidArgumentError("georeference.min_sigma_m must be > 0");
  if (max_iterations < 1) {
    return absl::InvalidArgumentError("georeference.max_iterations must be >= 1");
  }
  return absl::OkStatus();
}

Eigen::Vector3d Georeference::ToMap(const Geodetic& g) const {
  return enu_from_map.inverse() * plane.ToEnu(g);
}

Geodetic Georeference::ToGeodetic(const Eigen::Vector3d& map) const {
  return plane.ToGeodetic(enu_from_map * map);
}

Georeference Georeference::FromYawShift(const Geodetic& origin, double yaw_rad,
                                        const Eigen::Vector3d& shift) {
  Georeference g;
  g.plane = LocalTangentPlane(origin);
  g.yaw_rad = yaw_rad;
  g.enu_from_map.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  g.enu_from_map.translation() = shift;
  return g;
}

std::string Georeference::BriefReport() const {
  return absl::StrFormat(
      "GPS georeference: %d of %d fixes, rms %.2f m, track %.0f m, yaw %.1f deg, origin %.6f "
      "%.6f%s",
      inliers, fixes, rms_m, extent_m, yaw_rad * 180.0 / M_PI, plane.origin().lat_deg,
      plane.origin().lon_deg, converged ? "" : " (not converged)");
}

absl::StatusOr<Georeference> FitGeoreference(const std::vector<GeoFixPair>& pairs,
                                             const GeoreferenceOptions& options) {
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (static_cast<int>(pairs.size()) < options.min_fixes) {
    return absl::FailedPreconditionError(absl::StrCat("only ", pairs.size(),
                                                      " GPS fixes lie within the session's poses; ",
                                                      options.min_fixes, " are needed"));
  }
  Georeference g;
  g.plane = LocalTangentPlane(pairs.front().fix);
  g.fixes = static_cast<int>(pairs.size());
  const int n = g.fixes;
  std::vector<Eigen::Vector2d> map_xy(n), enu_xy(n);
  std::vector<double> dz(n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d enu = g.plane.ToEnu(pairs[i].fix);
    map_xy[i] = pairs[i].map_position.head<2>();
    enu_xy[i] = enu.head<2>();
    dz[i] = enu.z() - pairs[i].map_position.z();
  }
  g.extent_m = Extent(map_xy);
  if (g.extent_m < options.min_extent_m) {
    return absl::FailedPreconditionError(
        absl::StrFormat("the GPS fixes span only %.1f m of the session's track; at least %.1f m "
                        "are needed to orient the map",
                        g.extent_m, options.min_extent_m));
  }
  std::vector<int> inliers(n);
  for (int i = 0; i < n; ++i) inliers[i] = i;
  Eigen::Isometry2d enu_from_map_2d = Eigen::Isometry2d::Identity();
  for (g.iterations = 1; g.iterations <= options.max_iterations; ++g.iterations) {
    Eigen::MatrixXd src(2, inliers.size()), dst(2, inliers.size());
    for (size_t k = 0; k < inliers.size(); ++k) {
      src.col(k) = map_xy[inliers[k]];
      dst.col(k) = enu_xy[inliers[k]];
    }
    enu_from_map_2d.matrix() = Eigen::umeyama(src, dst, /*with_scaling=*/false);
    std::vector<double> residual(n);
    for (int i = 0; i < n; ++i) residual[i] = (enu_from_map_2d * map_xy[i] - enu_xy[i]).norm();
    std::vector<double> inlier_residuals;
    for (int i : inliers) inlier_residuals.push_back(residual[i]);
    const double sigma = std::max(options.min_sigma_m, 1.4826 * UpperMedian(inlier_residuals));
    std::vector<int> next;
    for (int i = 0; i < n; ++i) {
      if (residual[i] <= options.outlier_sigmas * sigma) next.push_back(i);
    }
    if (static_cast<int>(next.size()) < options.min_fixes) break;
    if (next == inliers) {
      g.converged = true;
      break;
    }
    inliers = std::move(next);
  }
  g.iterations = std::min(g.iterations, options.max_iterations);
  g.inliers = static_cast<int>(inliers.size());
  double sum = 0.0;
  std::vector<double> inlier_dz;
  for (int i : inliers) {
    sum += (enu_from_map_2d * map_xy[i] - enu_xy[i]).squaredNorm();
    inlier_dz.push_back(dz[i]);
  }
  g.rms_m = std::sqrt(sum / std::max(1, g.inliers));
  const Georeference placed = Georeference::FromYawShift(
      g.plane.origin(), std::atan2(enu_from_map_2d.linear()(1, 0), enu_from_map_2d.linear()(0, 0)),
      {enu_from_map_2d.translation().x(), enu_from_map_2d.translation().y(),
       UpperMedian(inlier_dz)});
  g.yaw_rad = placed.yaw_rad;
  g.enu_from_map = placed.enu_from_map;
  return g;
}

}  // namespace orchard::geometry
