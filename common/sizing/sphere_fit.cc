#include "sizing/sphere_fit.h"

#include <pcl/console/print.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/sample_consensus/ransac.h>
#include <pcl/sample_consensus/sac_model_sphere.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

namespace orchard::sizing {
namespace {

struct Sphere {
  Eigen::Vector3d center;
  double radius;
};

// Iteratively reweighted Gauss-Newton on r_k = |p_k - c| - R with Huber weights.
Sphere RefineSphere(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& subset,
                    Sphere sphere, double min_radius, double max_radius, double huber,
                    int iterations) {
  for (int it = 0; it < iterations; ++it) {
    Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
    Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
    for (const int k : subset) {
      const Eigen::Vector3d d = points[k] - sphere.center;
      const double distance = d.norm();
      if (distance < 1e-9) continue;
      const double residual = distance - sphere.radius;
      const double weight = std::abs(residual) <= huber ? 1.0 : huber / std::abs(residual);
      Eigen::Vector4d jacobian;
      jacobian << -d / distance, -1.0;
      normal += weight * jacobian * jacobian.transpose();
      rhs -= weight * jacobian * residual;
    }
    normal.diagonal().array() += 1e-9;
    const Eigen::Vector4d step = normal.ldlt().solve(rhs);
    if (!step.allFinite()) break;
    sphere.center += step.head<3>();
    sphere.radius = std::clamp(sphere.radius + step[3], min_radius, max_radius);
    if (step.norm() < 1e-7) break;
  }
  return sphere;
}

// Linearised covariance of (centre, radius): rms^2 (J^T J)^-1 over the subset.
Eigen::Matrix4d Covariance(const std::vector<Eigen::Vector3d>& points,
                           const std::vector<int>& subset, const Sphere& sphere, double rms) {
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  for (const int k : subset) {
    const Eigen::Vector3d d = points[k] - sphere.center;
    const double distance = d.norm();
    if (distance < 1e-9) continue;
    Eigen::Vector4d jacobian;
    jacobian << -d / distance, -1.0;
    normal += jacobian * jacobian.transpose();
  }
  const Eigen::FullPivLU<Eigen::Matrix4d> lu(normal);
  if (!lu.isInvertible()) return Eigen::Matrix4d::Constant(1e6);
  return rms * rms * lu.inverse();
}

double RmsResidual(const std::vector<Eigen::Vector3d>& points, const std::vector<int>& subset,
                   const Sphere& sphere) {
  double sum = 0.0;
  for (const int k : subset) {
    const double r = (points[k] - sphere.center).norm() - sphere.radius;
    sum += r * r;
  }
  return subset.empty() ? 0.0 : std::sqrt(sum / subset.size());
}

// The sphere x^2 + y^2 + z^2 + a x + b y + c z + d = 0 closest in the algebraic sense (Kasa),
// about the points' mean; nullopt when degenerate or outside the radius limits.
std::optional<Sphere> AlgebraicSphere(const std::vector<Eigen::Vector3d>& points, double min_radius,
                                      double max_radius) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Eigen::Matrix4d normal = Eigen::Matrix4d::Zero();
  Eigen::Vector4d rhs = Eigen::Vector4d::Zero();
  for (const Eigen::Vector3d& p : points) {
    const Eigen::Vector3d q = p - mean;
    Eigen::Vector4d row;
    row << q, 1.0;
    normal += row * row.transpose();
    rhs -= row * q.squaredNorm();
  }
  const Eigen::Vector4d x = normal.ldlt().solve(rhs);
  if (!x.allFinite()) return std::nullopt;
  const Eigen::Vector3d center = -0.5 * x.head<3>();
  const double r2 = center.squaredNorm() - x[3];
  if (!(r2 > 0.0)) return std::nullopt;
  const double radius = std::sqrt(r2);
  if (radius < min_radius || radius > max_radius) return std::nullopt;
  return Sphere{center + mean, radius};
}

}  // namespace

SphereFit FitSphere(const std::vector<Eigen::Vector3d>& points, const SizingOptions& options) {
  SphereFit fit;
  fit.points = static_cast<int>(points.size());
  if (fit.points < options.min_points_sphere) {
    fit.failure = "too few points";
    return fit;
  }
  const double min_radius = 0.5 * options.min_diameter_m;
  const double max_radius = 0.5 * options.max_diameter_m;

  Sphere sphere{Eigen::Vector3d::Zero(), 0.0};
  std::vector<int> inliers;
  std::optional<Sphere> start;
  if (options.sphere_algebraic_start) {
    start = AlgebraicSphere(points, min_radius, max_radius);
  }
  if (start) {
    std::vector<int> all(points.size());
    for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
    sphere = RefineSphere(points, all, *start, min_radius, max_radius, options.huber_scale_m, 20);
    for (int k = 0; k < fit.points; ++k) {
      const double r = (points[k] - sphere.center).norm() - sphere.radius;
      if (std::abs(r) <= options.ransac_threshold_m) inliers.push_back(k);
    }
    if (inliers.size() < 4) {
      fit.failure = "no sphere";
      return fit;
    }
    sphere =
        RefineSphere(points, inliers, sphere, min_radius, max_radius, options.huber_scale_m, 20);
  } else {
    pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
    cloud->reserve(points.size());
    for (const Eigen::Vector3d& p : points) {
      cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                     static_cast<float>(p.z())));
    }
    pcl::SampleConsensusModelSphere<pcl::PointXYZ>::Ptr model(
        new pcl::SampleConsensusModelSphere<pcl::PointXYZ>(cloud));
    model->setRadiusLimits(min_radius, max_radius);
    // "RANSAC found no model" is a result here (reported in SphereFit::failure), not a log line.
    pcl::console::setVerbosityLevel(pcl::console::L_ALWAYS);
    pcl::RandomSampleConsensus<pcl::PointXYZ> ransac(model);
    ransac.setDistanceThreshold(options.ransac_threshold_m);
    ransac.setMaxIterations(options.ransac_max_iterations);
    if (!ransac.computeModel()) {
      fit.failure = "RANSAC found no sphere";
      return fit;
    }
    ransac.getInliers(inliers);
    Eigen::VectorXf coefficients;
    ransac.getModelCoefficients(coefficients);
    if (coefficients.size() != 4 || inliers.size() < 4) {
      fit.failure = "RANSAC found no sphere";
      return fit;
    }
    sphere =
        RefineSphere(points, inliers,
                     {coefficients.head<3>().cast<double>(), static_cast<double>(coefficients[3])},
                     min_radius, max_radius, options.huber_scale_m, 20);
  }
  // Inliers of the refined sphere (the refinement may recover points RANSAC's sample missed).
  std::vector<int> refined_inliers;
  for (int k = 0; k < fit.points; ++k) {
    const double r = (points[k] - sphere.center).norm() - sphere.radius;
    if (std::abs(r) <= options.ransac_threshold_m) refined_inliers.push_back(k);
  }
  if (refined_inliers.size() >= inliers.size()) inliers = refined_inliers;
  fit.inliers = static_cast<int>(inliers.size());
  fit.center = sphere.center;
  fit.diameter_m = 2.0 * sphere.radius;
  fit.rms_m = RmsResidual(points, inliers, sphere);

  std::mt19937_64 rng(options.seed);
  std::uniform_int_distribution<size_t> pick(0, inliers.size() - 1);
  double sum = 0.0, sum2 = 0.0, center2 = 0.0;
  std::vector<int> sample(inliers.size());
  for (int b = 0; b < options.bootstrap_samples; ++b) {
    for (int& s : sample) s = inliers[pick(rng)];
    const Sphere resampled =
        RefineSphere(points, sample, sphere, min_radius, max_radius, options.huber_scale_m, 10);
    const double d = 2.0 * resampled.radius;
    sum += d;
    sum2 += d * d;
    center2 += (resampled.center - sphere.center).squaredNorm();
  }
  const double n = options.bootstrap_samples;
  // The bootstrap misses what the resamples share: a noisy cap's fit is biased (about -1 cm
  // in diameter at 1 cm range noise on 2.5-7.5 cm fruits, see sizing_test). The linearised
  // covariance and the residual RMS itself (a cap cannot resolve the diameter better than
  // the range noise) bound the sigma from below.
  const Eigen::Matrix4d covariance = Covariance(points, inliers, sphere, fit.rms_m);
  const double analytic_diameter = 2.0 * std::sqrt(std::max(0.0, covariance(3, 3)));
  const double analytic_center = std::sqrt(std::max(0.0, covariance.topLeftCorner<3, 3>().trace()));
  fit.diameter_sigma_m = std::max(
      {fit.rms_m, analytic_diameter, std::sqrt(std::max(0.0, sum2 / n - (sum / n) * (sum / n)))});
  fit.center_sigma_m = std::max(analytic_center, std::sqrt(center2 / n));

  const bool at_limit = sphere.radius <= min_radius + 1e-4 || sphere.radius >= max_radius - 1e-4;
  if (fit.inliers < options.min_inlier_fraction * fit.points) {
    fit.failure = "too few inliers";
  } else if (at_limit) {
    fit.failure = "radius at a limit";
  } else if (fit.diameter_sigma_m > options.max_sphere_sigma_m) {
    fit.failure = "diameter too uncertain";
  } else {
    fit.valid = true;
  }
  return fit;
}

}  // namespace orchard::sizing
