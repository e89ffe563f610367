#include "sizing/size_estimate.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>

#include "sizing/mask_extent.h"
#include "sizing/sphere_fit.h"
#include "tests/unit/sizing/cap_points.h"

namespace orchard::sizing {
namespace {

// The `row` scenario's camera (0.4 of the real 2448 x 2048), with radtan distortion.
geometry::CameraModel RowCamera() {
  geometry::CameraModel camera;
  camera.width = 979;
  camera.height = 819;
  camera.fx = 958.0;
  camera.fy = 960.0;
  camera.cx = 500.0;
  camera.cy = 413.0;
  camera.k1 = -0.11;
  camera.k2 = 0.05;
  camera.p1 = 3e-4;
  camera.p2 = -2e-4;
  return camera;
}

// Camera at map (x, 0, 0) looking along map +y (camera x = map x, camera y = -map z).
geometry::Pose CameraAt(double x) {
  geometry::Pose pose = geometry::Pose::Identity();
  pose.linear() << 1, 0, 0, 0, 0, 1, 0, -1, 0;
  pose.translation() = Eigen::Vector3d(x, 0.0, 0.0);
  return pose;
}

// The mask of the fruit in the view: pixels whose ray hits the sphere, minus an occluder
// half-plane covering `occluded` of it (0..1), with the boundary eroded or dilated by 1 px.
fusion::Observation MakeObservation(const geometry::CameraModel& camera,
                                    const fusion::CameraView& view, const Fruit& fruit,
                                    double occluded, int boundary, int points,
                                    std::mt19937_64& rng) {
  fusion::Observation o;
  o.frame = view.frame;
  const geometry::Pose camera_from_map = view.map_from_camera.inverse();
  const Eigen::Vector3d c = camera_from_map * fruit.center;
  const double r = 0.5 * fruit.diameter;
  const auto center_px = geometry::Project(camera, c);
  const int half = static_cast<int>(camera.fx * fruit.diameter / c.z()) + 6;
  cv::Mat full(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double angle = 2.0 * M_PI * u(rng);
  const Eigen::Vector2d normal(std::cos(angle), std::sin(angle));
  const double cut_px = (1.0 - 2.0 * occluded) * camera.fx * r / c.z();
  for (int v = static_cast<int>(center_px->y()) - half; v <= center_px->y() + half; ++v) {
    for (int x = static_cast<int>(center_px->x()) - half; x <= center_px->x() + half; ++x) {
      if (x < 0 || v < 0 || x >= camera.width || v >= camera.height) continue;
      const Eigen::Vector3d ray = geometry::Unproject(camera, Eigen::Vector2d(x, v));
      const double along = ray.dot(c);
      if ((c - along * ray).norm() > r) continue;
      if (occluded > 0.0 && (Eigen::Vector2d(x, v) - *center_px).dot(normal) > cut_px) continue;
      full.at<uint8_t>(v, x) = 255;
    }
  }
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(3, 3));
  if (boundary > 0) cv::dilate(full, full, kernel);
  if (boundary < 0) cv::erode(full, full, kernel);
  o.box = cv::boundingRect(full);
  o.mask = full(o.box).clone();
  o.area_px = cv::countNonZero(o.mask);
  const cv::Moments m = cv::moments(full, true);
  o.pixel_centroid = Eigen::Vector2d(m.m10 / m.m00, m.m01 / m.m00);
  o.points_map = CapPoints(fruit, view.map_from_camera.translation(), points, 0.01, 1.2, rng);
  std::vector<double> depths;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3f& p : o.points_map) {
    depths.push_back((camera_from_map * p.cast<double>()).z());
    sum += p.cast<double>();
  }
  std::nth_element(depths.begin(), depths.begin() + depths.size() / 2, depths.end());
  o.depth_m = depths[depths.size() / 2];
  o.centroid_map = sum / static_cast<double>(o.points_map.size());
  return o;
}

struct Trial {
  Fruit fruit;
  std::vector<fusion::CameraView> views;
  std::vector<fusion::Observation> observations;
};

// A fruit 1.2 m in front of a camera passing by, 5 observations, `occluded_share` of them
// hidden 20-70 % (a straight leaf edge), boundary noise +-1 px (eroded, kept or dilated);
// LiDAR points: 6000 d^2 per observation (30000 d^2 over the five).
Trial MakeTrial(const geometry::CameraModel& camera, double diameter, double occluded_share,
                std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Trial trial;
  trial.fruit = {Eigen::Vector3d(0.4 * u(rng), 1.2 + 0.1 * u(rng), 0.3 * u(rng) - 0.15), diameter};
  const int points = std::max(4, static_cast<int>(30000 * diameter * diameter / 5.0));
  for (int i = 0; i < 5; ++i) {
    fusion::CameraView view;
    view.frame = i;
    view.map_from_camera = CameraAt(-0.2 + 0.2 * i);
    trial.views.push_back(view);
    const double occluded = u(rng) < occluded_share ? 0.2 + 0.5 * u(rng) : 0.0;
    const int boundary = static_cast<int>(std::floor(3.0 * u(rng))) - 1;
    trial.observations.push_back(
        MakeObservation(camera, view, trial.fruit, occluded, boundary, points, rng));
  }
  return trial;
}

struct ErrorStats {
  double mae = 0.0, bias = 0.0, max_abs = 0.0;
  int n = 0, within_2_sigma = 0;
  void Add(double estimate, double truth, double sigma) {
    const double e = estimate - truth;
    mae += std::abs(e);
    bias += e;
    max_abs = std::max(max_abs, std::abs(e));
    within_2_sigma += std::abs(e) <= 2.0 * sigma;
    ++n;
  }
  void Print(const char* what) const {
    std::printf("%-28s n=%3d MAE %.2f cm, bias %+.2f cm, max %.2f cm, |e|<=2 sigma %d%%\n", what, n,
                100.0 * mae / n, 100.0 * bias / n, 100.0 * max_abs,
                n ? 100 * within_2_sigma / n : 0);
  }
  double Mae() const { return mae / n; }
};

TEST(SizingOptionsTest, RejectsBadValues) {
  SizingOptions options;
  EXPECT_TRUE(options.Validate().ok());
  options.min_diameter_m = 0.2;
  EXPECT_FALSE(options.Validate().ok());
  options = SizingOptions();
  options.mask_percentile = 1.5;
  EXPECT_FALSE(options.Validate().ok());
  options = SizingOptions();
  options.min_points_sphere = 3;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(SphereFitTest, ExactSphereIsRecovered) {
  std::mt19937_64 rng(1);
  const Fruit fruit{Eigen::Vector3d(0.1, 1.3, 0.2), 0.07};
  const auto points = CapPoints(fruit, Eigen::Vector3d::Zero(), 200, 0.0, 1.2, rng);
  std::vector<Eigen::Vector3d> p;
  for (const auto& q : points) p.push_back(q.cast<double>());
  const SphereFit fit = FitSphere(p, SizingOptions());
  ASSERT_TRUE(fit.valid) << fit.failure;
  EXPECT_NEAR(fit.diameter_m, 0.07, 1e-4);
  EXPECT_LT((fit.center - fruit.center).norm(), 1e-4);
  EXPECT_EQ(fit.inliers, 200);
}

TEST(SphereFitTest, NoisyCapsAreWeakButTheSigmaSaysSo) {
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ErrorStats stats;
  int valid = 0;
  double sigma_sum = 0.0;
  for (int t = 0; t < 60; ++t) {
    const Fruit fruit{Eigen::Vector3d(0.3 * u(rng), 1.2, 0.2 * u(rng)), 0.025 + 0.05 * u(rng)};
    const int n = static_cast<int>(30000 * fruit.diameter * fruit.diameter);
    std::vector<Eigen::Vector3d> p;
    for (const auto& q : CapPoints(fruit, Eigen::Vector3d::Zero(), n, 0.01, 1.2, rng)) {
      p.push_back(q.cast<double>());
    }
    const SphereFit fit = FitSphere(p, SizingOptions());
    if (!fit.valid) continue;
    ++valid;
    sigma_sum += fit.diameter_sigma_m;
    stats.Add(fit.diameter_m, fruit.diameter, fit.diameter_sigma_m);
  }
  stats.Print("sphere fit, 1 cm noise");
  std::printf("  valid fits %d / 60, mean sigma %.2f cm\n", valid,
              100.0 * sigma_sum / std::max(valid, 1));
  // Weak: biased about -1 cm, and the sigma (at least the residual RMS) says centimetres.
  ASSERT_GT(valid, 40);
  EXPECT_LT(stats.Mae(), 0.015);
  EXPECT_GT(sigma_sum / valid, 0.004);
  EXPECT_GE(stats.within_2_sigma, 0.5 * stats.n);
}

// The algebraic start (sizing.sphere_algebraic_start) recovers an exact sphere; caps moved by
// 0.5 mm of range noise change its diameter by well under a millimetre (as RANSAC's: 0.27
// against 0.28 mm here); a flat patch gives no sphere.
TEST(SphereFitTest, AlgebraicStartIsExactAndMovesLittleWithTheInput) {
  SizingOptions algebraic;
  algebraic.sphere_algebraic_start = true;
  std::mt19937_64 rng(3);
  {
    const Fruit fruit{Eigen::Vector3d(0.1, 1.3, 0.2), 0.07};
    std::vector<Eigen::Vector3d> p;
    for (const auto& q : CapPoints(fruit, Eigen::Vector3d::Zero(), 200, 0.0, 1.2, rng)) {
      p.push_back(q.cast<double>());
    }
    const SphereFit fit = FitSphere(p, algebraic);
    ASSERT_TRUE(fit.valid) << fit.failure;
    EXPECT_NEAR(fit.diameter_m, 0.07, 1e-4);
    EXPECT_LT((fit.center - fruit.center).norm(), 1e-4);
  }
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double moved[2] = {0.0, 0.0};
  int pairs = 0;
  for (int t = 0; t < 60; ++t) {
    const Fruit fruit{Eigen::Vector3d(0.3 * u(rng), 1.2, 0.2 * u(rng)), 0.04 + 0.04 * u(rng)};
    std::vector<Eigen::Vector3d> p, q;
    for (const auto& point : CapPoints(fruit, Eigen::Vector3d::Zero(), 40, 0.005, 1.0, rng)) {
      p.push_back(point.cast<double>());
      q.push_back(p.back() + 0.0005 * gauss(rng) * p.back().normalized());
    }
    const SizingOptions options[2] = {SizingOptions(), algebraic};
    bool both = true;
    double change[2];
    for (int k = 0; k < 2; ++k) {
      const SphereFit a = FitSphere(p, options[k]), b = FitSphere(q, options[k]);
      both = both && a.valid && b.valid;
      change[k] = std::abs(a.diameter_m - b.diameter_m);
    }
    if (!both) continue;
    ++pairs;
    moved[0] += change[0];
    moved[1] += change[1];
  }
  std::printf("mean diameter change over %d pairs: RANSAC start %.2f mm, algebraic %.2f mm\n",
              pairs, 1e3 * moved[0] / std::max(pairs, 1), 1e3 * moved[1] / std::max(pairs, 1));
  ASSERT_GT(pairs, 30);
  EXPECT_LT(moved[1] / pairs, 0.0005);

  // A flat patch of leaf: no fruit-sized sphere, with either start.
  std::vector<Eigen::Vector3d> flat;
  for (int i = 0; i < 100; ++i) flat.emplace_back(0.1 * u(rng), 1.0, 0.1 * u(rng));
  const SphereFit with = FitSphere(flat, algebraic), without = FitSphere(flat, SizingOptions());
  EXPECT_FALSE(with.valid) << with.diameter_m;
  EXPECT_FALSE(without.valid) << without.diameter_m;
}

TEST(MaskExtentTest, HighPercentileResistsOcclusion) {
  const geometry::CameraModel camera = RowCamera();
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ErrorStats percentile, median;
  for (int t = 0; t < 40; ++t) {
    const Trial trial = MakeTrial(camera, 0.025 + 0.05 * u(rng), 0.5, rng);
    const MaskEstimate mask = EstimateFromMasks(trial.observations, camera, SizingOptions());
    ASSERT_TRUE(mask.valid) << mask.failure;
    EXPECT_EQ(mask.observations, 5);
    percentile.Add(mask.diameter_m, trial.fruit.diameter, mask.sigma_m);
    SizingOptions at_median;
    at_median.mask_percentile = 0.5;
    median.Add(EstimateFromMasks(trial.observations, camera, at_median).diameter_m,
               trial.fruit.diameter, 1.0);
  }
  percentile.Print("mask p80, 50% occluded");
  median.Print("mask median, 50% occluded");
  EXPECT_LT(percentile.Mae(), 0.003);
  EXPECT_LT(percentile.Mae(), median.Mae());
  EXPECT_GE(percentile.within_2_sigma, 0.7 * percentile.n);
}

TEST(MaskExtentTest, SkipsMasksAtTheBorderOrWithoutDepth) {
  const geometry::CameraModel camera = RowCamera();
  fusion::Observation o;
  o.box = cv::Rect(0, 100, 30, 30);
  o.area_px = 700;
  o.depth_m = 1.2;
  o.pixel_centroid = Eigen::Vector2d(15, 115);
  EXPECT_FALSE(MaskDiameter(o, camera, SizingOptions()).has_value());
  o.box.x = 100;
  o.pixel_centroid.x() = 115;
  EXPECT_TRUE(MaskDiameter(o, camera, SizingOptions()).has_value());
  o.depth_m = 0.0;
  EXPECT_FALSE(MaskDiameter(o, camera, SizingOptions()).has_value());
}

TEST(SizeEstimateTest, CombinedEstimateAgainstTruth) {
  const geometry::CameraModel camera = RowCamera();
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  ErrorStats all;
  int combined = 0;
  double centroid_error = 0.0, center_error = 0.0;
  for (int t = 0; t < 40; ++t) {
    const Trial trial = MakeTrial(camera, 0.025 + 0.05 * u(rng), 0.4, rng);
    const auto estimate = EstimateSize(trial.observations, camera, SizingOptions(), trial.views);
    ASSERT_TRUE(estimate.ok()) << estimate.status();
    ASSERT_TRUE(estimate->diameter_m.has_value());
    ASSERT_TRUE(estimate->sigma_m.has_value());
    all.Add(*estimate->diameter_m, trial.fruit.diameter, *estimate->sigma_m);
    combined += estimate->method == "combined";
    if (estimate->method == "combined") {
      EXPECT_LE(*estimate->sigma_m, *estimate->mask_sigma_m + 1e-12);
      EXPECT_LE(*estimate->sigma_m, *estimate->sphere_sigma_m + 1e-12);
    }
    ASSERT_TRUE(estimate->center_map.has_value());
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    int n = 0;
    for (const auto& o : trial.observations) {
      for (const auto& p : o.points_map) centroid += p.cast<double>(), ++n;
    }
    centroid /= n;
    centroid_error += (centroid - trial.fruit.center).norm() / 40.0;
    center_error += (*estimate->center_map - trial.fruit.center).norm() / 40.0;
    EXPECT_EQ(estimate->center_method, "pushed_centroid");
  }
  all.Print("EstimateSize, 40% occluded");
  std::printf("  combined %d / 40; centre error: point centroid %.2f cm, center_map %.2f cm\n",
              combined, 100.0 * centroid_error, 100.0 * center_error);
  EXPECT_LT(all.Mae(), 0.003);
  EXPECT_LT(center_error, 0.5 * centroid_error);
}

TEST(SizeEstimateTest, TooSparseWithoutPointsOrDepth) {
  const geometry::CameraModel camera = RowCamera();
  fusion::Observation o;
  o.box = cv::Rect(100, 100, 30, 30);
  o.area_px = 700;
  const auto empty = EstimateSize({}, camera, SizingOptions());
  ASSERT_TRUE(empty.ok());
  EXPECT_EQ(empty->method, "too_sparse");
  EXPECT_FALSE(empty->diameter_m.has_value());
  EXPECT_FALSE(empty->center_map.has_value());
  const auto no_depth = EstimateSize({o}, camera, SizingOptions());
  ASSERT_TRUE(no_depth.ok());
  EXPECT_EQ(no_depth->method, "too_sparse");
  SizingOptions bad;
  bad.max_diameter_m = 0.0;
  EXPECT_FALSE(EstimateSize({o}, camera, bad).ok());
}

TEST(SizeEstimateTest, DuplicatePointsCountOnce) {
  const geometry::CameraModel camera = RowCamera();
  std::mt19937_64 rng(5);
  Trial trial = MakeTrial(camera, 0.06, 0.0, rng);
  const auto once = EstimateSize(trial.observations, camera, SizingOptions());
  trial.observations.push_back(trial.observations.front());
  const auto twice = EstimateSize(trial.observations, camera, SizingOptions());
  ASSERT_TRUE(once.ok() && twice.ok());
  EXPECT_EQ(once->points, twice->points);
}

}  // namespace
}  // namespace orchard::sizing
