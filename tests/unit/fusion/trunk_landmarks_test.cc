#include "fusion/trunk_landmarks.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace orchard::fusion {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::vector<Eigen::Vector2d> Arc(const Eigen::Vector2d& center, double radius, double from_rad,
                                 double to_rad, int n, double noise, std::mt19937* rng) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::vector<Eigen::Vector2d> out;
  for (int i = 0; i < n; ++i) {
    const double a = from_rad + (to_rad - from_rad) * i / (n - 1);
    const double r = radius + noise * gauss(*rng);
    out.push_back(center + r * Eigen::Vector2d(std::cos(a), std::sin(a)));
  }
  return out;
}

// Reference: the geometric cost sum (|p - c| - r)^2 with the best r for c (the mean distance)
// minimised by brute force on a grid around `guess`.
Eigen::Vector2d BruteForceCenter(const std::vector<Eigen::Vector2d>& points,
                                 const Eigen::Vector2d& guess, double half_width, double step) {
  double best = std::numeric_limits<double>::max();
  Eigen::Vector2d best_c = guess;
  for (double dx = -half_width; dx <= half_width + 1e-12; dx += step) {
    for (double dy = -half_width; dy <= half_width + 1e-12; dy += step) {
      const Eigen::Vector2d c = guess + Eigen::Vector2d(dx, dy);
      double mean = 0.0;
      for (const Eigen::Vector2d& p : points) mean += (p - c).norm();
      mean /= points.size();
      double cost = 0.0;
      for (const Eigen::Vector2d& p : points) cost += std::pow((p - c).norm() - mean, 2);
      if (cost < best) best = cost, best_c = c;
    }
  }
  return best_c;
}

TEST(FitCircleTest, ExactArcs) {
  std::mt19937 rng(1);
  for (const double span : {2 * kPi, kPi, kPi / 2}) {
    const Eigen::Vector2d center(3.2, -1.7);
    const CircleFit fit = FitCircle(Arc(center, 0.07, 0.3, 0.3 + span, 40, 0.0, &rng));
    ASSERT_TRUE(fit.ok) << span;
    EXPECT_NEAR((fit.center - center).norm(), 0.0, 1e-9) << span;
    EXPECT_NEAR(fit.radius, 0.07, 1e-9) << span;
    EXPECT_LT(fit.rms, 1e-9) << span;
  }
}

TEST(FitCircleTest, NoisyHalfCircleMatchesTheBruteForceOptimum) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::Vector2d center(1.0 + trial, 0.5);
    // Seen from -y: the half facing the sensor, 1 cm of range noise.
    const std::vector<Eigen::Vector2d> points = Arc(center, 0.05, -kPi, 0.0, 60, 0.01, &rng);
    const CircleFit fit = FitCircle(points);
    ASSERT_TRUE(fit.ok);
    const Eigen::Vector2d reference = BruteForceCenter(points, fit.center, 0.01, 0.0002);
    EXPECT_LT((fit.center - reference).norm(), 0.0004) << trial;
    EXPECT_LT((fit.center - center).norm(), 0.03) << trial;
    // Less certain along the line of sight (y) than across it.
    EXPECT_GT(fit.center_covariance(1, 1), fit.center_covariance(0, 0)) << trial;
    EXPECT_NEAR(fit.rms, 0.01, 0.004) << trial;
  }
}

TEST(FitCircleTest, DegenerateInput) {
  EXPECT_FALSE(FitCircle({}).ok);
  EXPECT_FALSE(FitCircle({{0, 0}, {1, 1}}).ok);
  EXPECT_FALSE(FitCircle({{0, 0}, {1, 1}, {2, 2}, {3, 3}}).ok);  // collinear
}

// Ground at z = 0.05 with 2 cm spacing, stems (radius 5 cm, half seen from the sensor at the
// origin), a wall (too wide) and a low tuft (too short).
std::vector<Eigen::Vector3f> Scene(const std::vector<Eigen::Vector2d>& stems) {
  std::vector<Eigen::Vector3f> points;
  for (double x = -9; x <= 9; x += 0.05) {
    for (double y = -9; y <= 9; y += 0.05) points.emplace_back(x, y, 0.05f);
  }
  for (const Eigen::Vector2d& c : stems) {
    const double facing = std::atan2(-c.y(), -c.x());
    for (double z = 0.05; z < 1.2; z += 0.02) {
      for (double a = facing - 1.3; a <= facing + 1.3; a += 0.1) {
        points.emplace_back(c.x() + 0.05 * std::cos(a), c.y() + 0.05 * std::sin(a), z);
      }
    }
  }
  for (double x = 2.0; x < 3.0; x += 0.02) {
    for (double z = 0.05; z < 1.0; z += 0.03) points.emplace_back(x, -3.0f, z);
  }
  for (double a = 0; a < 2 * kPi; a += 0.2) {
    points.emplace_back(-2 + 0.04 * std::cos(a), 2 + 0.04 * std::sin(a), 0.3f);
  }
  return points;
}

TEST(ExtractTrunksTest, FindsTheStemsOnly) {
  const std::vector<Eigen::Vector2d> stems = {{1.5, 1.75}, {2.5, 1.75}, {-3.0, -1.75}, {9.5, 0}};
  TrunkLandmarkOptions options;
  const std::vector<TrunkObservation> found =
      ExtractTrunks(Scene(stems), Eigen::Vector3d::Zero(), options);
  ASSERT_EQ(found.size(), 3u);  // the fourth is beyond max_range_m
  for (int k = 0; k < 3; ++k) {
    double nearest = 1e9;
    for (const TrunkObservation& o : found)
      nearest = std::min(nearest, (o.center.head<2>() - stems[k]).norm());
    EXPECT_LT(nearest, 0.005) << k;
  }
  for (const TrunkObservation& o : found) {
    EXPECT_NEAR(o.radius, 0.05, 0.005);
    EXPECT_NEAR(o.center.z(), 0.05 + 0.5 * (options.slice_min_m + options.slice_max_m), 0.02);
    EXPECT_GE(o.points, options.min_points);
  }
  options.max_radius_m = 0.04;  // narrower than the stems
  EXPECT_TRUE(ExtractTrunks(Scene(stems), Eigen::Vector3d::Zero(), options).empty());
}

TEST(TrunkLandmarksTest, AssociateUpdateAndPrune) {
  TrunkLandmarkOptions options;
  options.min_landmark_observations = 2;
  TrunkLandmarks landmarks(options);
  landmarks.Update(
      {{0, 0, 0.3}, {1, 0, 0.3}, {5, 0, 0.3}, {5.4, 0, 0.3}},
      {TrunkLandmarks::kNone, TrunkLandmarks::kNone, TrunkLandmarks::kNone, TrunkLandmarks::kNone});
  ASSERT_EQ(landmarks.landmarks().size(), 4u);
  // Young landmarks (one observation) match only with include_young.
  EXPECT_EQ(landmarks.Associate({{0.1, 0}}, false), std::vector<int>({TrunkLandmarks::kAmbiguous}));
  EXPECT_EQ(landmarks.Associate({{0.1, 0}}, true), std::vector<int>({0}));
  landmarks.Update({{0.1, 0, 0.3}, {1.0, 0.1, 0.3}}, {0, 1});
  EXPECT_NEAR(landmarks.landmarks()[0].center.x(), 0.05, 1e-12);
  EXPECT_NEAR(landmarks.landmarks()[1].center.y(), 0.05, 1e-12);
  EXPECT_EQ(landmarks.landmarks()[0].observations, 2);
  // Within the gate, beyond it, and halfway between two.
  EXPECT_EQ(landmarks.Associate({{0.05, 0.1}, {0.05, 0.5}, {5.2, 0.0}}, true),
            std::vector<int>({0, TrunkLandmarks::kNone, TrunkLandmarks::kAmbiguous}));
  // An ambiguous centre adds no landmark; one with none near adds one.
  landmarks.Update({{5.2, 0.0, 0.3}, {3.0, 0.0, 0.3}},
                   {TrunkLandmarks::kAmbiguous, TrunkLandmarks::kNone});
  ASSERT_EQ(landmarks.landmarks().size(), 5u);
  EXPECT_NEAR(landmarks.landmarks()[4].center.x(), 3.0, 1e-12);
  landmarks.Prune(Eigen::Vector3d(5, 0, 0), 4.5);
  ASSERT_EQ(landmarks.landmarks().size(), 4u);
  EXPECT_NEAR(landmarks.landmarks()[0].center.x(), 1.0, 1e-12);
}

TEST(TrunkLandmarkOptionsTest, Validate) {
  EXPECT_TRUE(TrunkLandmarkOptions().Validate().ok());
  auto invalid = [](auto change) {
    TrunkLandmarkOptions o;
    change(o);
    return !o.Validate().ok();
  };
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.max_range_m = 0; }));
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.slice_max_m = o.slice_min_m; }));
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.min_radius_m = o.max_radius_m; }));
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.min_height_fraction = 1.5; }));
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.ambiguity_ratio = 0.5; }));
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.min_points = 2; }));
  EXPECT_TRUE(invalid([](TrunkLandmarkOptions& o) { o.min_sigma_m = -1; }));
}

}  // namespace
}  // namespace orchard::fusion
