#include "sizing/one_sphere.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/unit/sizing/cap_points.h"

namespace orchard::sizing {
namespace {

const Eigen::Vector3d kSensor(0.0, -1.5, 0.0);
constexpr double kNoise = 0.005;

std::vector<Eigen::Vector3d> ToDouble(const std::vector<Eigen::Vector3f>& points) {
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3f& p : points) out.push_back(p.cast<double>());
  return out;
}

// A fruit's cap cut by a leaf along x = fruit centre + gap / 2 .. - gap / 2: two pieces.
std::pair<std::vector<Eigen::Vector3d>, std::vector<Eigen::Vector3d>> Pieces(const Fruit& fruit,
                                                                             double gap,
                                                                             std::mt19937_64& rng) {
  std::vector<Eigen::Vector3d> left, right;
  for (const Eigen::Vector3d& p : ToDouble(CapPoints(fruit, kSensor, 400, kNoise, 1.2, rng))) {
    const double x = p.x() - fruit.center.x();
    if (x < -0.5 * gap) left.push_back(p);
    if (x > 0.5 * gap) right.push_back(p);
  }
  return {left, right};
}

// The limits as the sphere merge sets them: 1.25 x the fruit's diameter, 1.2 x the RMS of a
// whole fruit's own fit.
OneSphereLimits LimitsFor(double diameter_m, std::mt19937_64& rng) {
  const Fruit whole{Eigen::Vector3d(0.0, 0.0, 0.0), diameter_m};
  const SphereFit own =
      FitSphere(ToDouble(CapPoints(whole, kSensor, 200, kNoise, 1.2, rng)), SizingOptions{});
  EXPECT_TRUE(own.valid) << own.failure;
  OneSphereLimits limits;
  limits.max_diameter_m = 1.25 * diameter_m;
  limits.max_rms_m = 1.2 * own.rms_m;
  return limits;
}

TEST(OneSphereTest, PiecesOfOneFruitAreOneSphere) {
  std::mt19937_64 rng(11);
  const Fruit fruit{Eigen::Vector3d(0.3, 0.2, 0.1), 0.07};
  const OneSphereLimits limits = LimitsFor(0.07, rng);
  for (double gap : {0.0, 0.01, 0.02}) {
    const auto [a, b] = Pieces(fruit, gap, rng);
    const OneSphereResult r = TestOneSphere(a, b, limits, SizingOptions{});
    EXPECT_TRUE(r.one) << "gap " << gap << ": " << r.reason;
    EXPECT_NEAR(r.fit.diameter_m, 0.07, 0.01) << "gap " << gap;
    EXPECT_GT(std::min(r.share_a, r.share_b), 0.9);
  }
}

// Two fruits touching or nearly: with the diameter limit, a sphere through both is too large;
// without it (12 cm, the sizing default), the larger sphere fits badly or holds few of one set.
TEST(OneSphereTest, TwoFruitsSideBySideAreNot) {
  std::mt19937_64 rng(12);
  OneSphereLimits limits = LimitsFor(0.07, rng);
  for (double max_diameter : {limits.max_diameter_m, 0.12})
    for (double apart : {0.07, 0.08, 0.10}) {
      limits.max_diameter_m = max_diameter;
      const Fruit left{Eigen::Vector3d(0.0, 0.0, 0.0), 0.07};
      const Fruit right{Eigen::Vector3d(apart, 0.0, 0.0), 0.07};
      const OneSphereResult r = TestOneSphere(
          ToDouble(CapPoints(left, kSensor, 200, kNoise, 1.2, rng)),
          ToDouble(CapPoints(right, kSensor, 200, kNoise, 1.2, rng)), limits, SizingOptions{});
      EXPECT_FALSE(r.one) << "centres " << apart << " m apart: fit " << r.fit.diameter_m
                          << " m, rms " << r.fit.rms_m << ", shares " << r.share_a << " / "
                          << r.share_b;
    }
}

// A fruit and the near half of its neighbour (the neighbour's other half behind a leaf): a
// sphere of fruit size holds the first and few of the second, or fits both badly.
TEST(OneSphereTest, AFruitAndAPieceOfItsNeighbourAreNot) {
  std::mt19937_64 rng(15);
  const OneSphereLimits limits = LimitsFor(0.07, rng);
  for (double apart : {0.07, 0.075, 0.08}) {
    const Fruit left{Eigen::Vector3d(0.0, 0.0, 0.0), 0.07};
    const Fruit right{Eigen::Vector3d(apart, 0.0, 0.0), 0.07};
    std::vector<Eigen::Vector3d> near_half;
    for (const Eigen::Vector3d& p : ToDouble(CapPoints(right, kSensor, 300, kNoise, 1.2, rng))) {
      if (p.x() < apart) near_half.push_back(p);
    }
    const OneSphereResult r =
        TestOneSphere(ToDouble(CapPoints(left, kSensor, 200, kNoise, 1.2, rng)), near_half, limits,
                      SizingOptions{});
    EXPECT_FALSE(r.one) << "centres " << apart << " m apart: fit " << r.fit.diameter_m << " m, rms "
                        << r.fit.rms_m << ", shares " << r.share_a << " / " << r.share_b;
  }
}

TEST(OneSphereTest, AFruitLargerThanTheLimitIsNotOne) {
  std::mt19937_64 rng(13);
  const OneSphereLimits limits = LimitsFor(0.06, rng);  // 7.5 cm at most
  const auto [a, b] = Pieces(Fruit{Eigen::Vector3d::Zero(), 0.10}, 0.0, rng);
  const OneSphereResult r = TestOneSphere(a, b, limits, SizingOptions{});
  EXPECT_FALSE(r.one);
  EXPECT_FALSE(r.reason.empty());
}

// Each limit refuses on its own: the fit's RMS, and the share of a set on the sphere.
TEST(OneSphereTest, TheRmsAndShareLimitsRefuse) {
  std::mt19937_64 rng(16);
  const OneSphereLimits limits = LimitsFor(0.07, rng);
  const Fruit fruit{Eigen::Vector3d::Zero(), 0.07};
  auto [a, b] = Pieces(fruit, 0.0, rng);
  ASSERT_TRUE(TestOneSphere(a, b, limits, SizingOptions{}).one);

  OneSphereLimits tight = limits;
  tight.max_rms_m = 0.5 * limits.max_rms_m;
  const OneSphereResult rms = TestOneSphere(a, b, tight, SizingOptions{});
  EXPECT_FALSE(rms.one);
  EXPECT_NE(rms.reason.find("rms"), std::string::npos) << rms.reason;

  // Twice as many points again 5 cm outside the fruit (leaves behind a piece's mask).
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const size_t n = b.size();
  for (size_t i = 0; i < 2 * n; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    b.push_back((0.035 + 0.05) * dir);
  }
  const OneSphereResult share = TestOneSphere(a, b, limits, SizingOptions{});
  EXPECT_FALSE(share.one);
  EXPECT_NE(share.reason.find("on the sphere"), std::string::npos) << share.reason;
  EXPECT_LT(share.share_b, 0.4);
}

TEST(OneSphereTest, TooFewPointsOrNoLimitsAreNotOne) {
  std::mt19937_64 rng(14);
  const OneSphereLimits limits = LimitsFor(0.07, rng);
  auto [a, b] = Pieces(Fruit{Eigen::Vector3d::Zero(), 0.07}, 0.0, rng);
  b.resize(3);
  const OneSphereResult few = TestOneSphere(a, b, limits, SizingOptions{});
  EXPECT_FALSE(few.one);
  EXPECT_NE(few.reason.find("fewer than"), std::string::npos) << few.reason;

  OneSphereLimits none = limits;
  none.max_diameter_m = 0.01;  // below SizingOptions::min_diameter_m
  auto [c, d] = Pieces(Fruit{Eigen::Vector3d::Zero(), 0.07}, 0.0, rng);
  EXPECT_FALSE(TestOneSphere(c, d, none, SizingOptions{}).one);
}

}  // namespace
}  // namespace orchard::sizing
