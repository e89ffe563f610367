#include "geometry/georeference.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace orchard::geometry {
namespace {

const Geodetic kOrigin{40.157, -76.307, 110.0};

// A walk along a row and back, 40 m, in a map frame yawed `yaw` and shifted from ENU.
std::vector<GeoFixPair> Walk(double yaw, const Eigen::Vector3d& shift, double noise_m,
                             double length_m, int outliers, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_m);
  const LocalTangentPlane plane(kOrigin);
  Eigen::Isometry3d enu_from_map = Eigen::Isometry3d::Identity();
  enu_from_map.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  enu_from_map.translation() = shift;
  std::vector<GeoFixPair> pairs;
  for (int i = 0; i < 200; ++i) {
    const double s = length_m * (i < 100 ? i / 99.0 : (199 - i) / 99.0);
    const Eigen::Vector3d map(s, i < 100 ? 0.0 : 2.5, 0.3 * std::sin(i * 0.1));
    Eigen::Vector3d enu = enu_from_map * map + Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    if (i % 37 == 5 && outliers-- > 0) enu += Eigen::Vector3d(6.0, -4.0, 0.0);
    pairs.push_back({map, plane.ToGeodetic(enu)});
  }
  return pairs;
}

TEST(GeoreferenceTest, RecoversYawAndShiftThroughNoiseAndOutliers) {
  const double yaw = 2.2;
  const Eigen::Vector3d shift(-35.0, 12.0, 4.0);
  absl::StatusOr<Georeference> g = FitGeoreference(Walk(yaw, shift, 0.3, 40.0, /*outliers=*/5, 3));
  ASSERT_TRUE(g.ok()) << g.status();
  EXPECT_TRUE(g->converged);
  EXPECT_EQ(g->fixes, 200);
  EXPECT_LE(g->inliers, 195);
  EXPECT_GE(g->inliers, 185);
  EXPECT_NEAR(std::remainder(g->yaw_rad - yaw, 2 * M_PI), 0.0, 0.02);
  EXPECT_LT(g->rms_m, 0.6);
  // A point of the map lands where the truth puts it (the plane's origin is the first fix).
  const LocalTangentPlane truth_plane(kOrigin);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  truth.translation() = shift;
  const Eigen::Vector3d tree(20.0, 1.25, 0.0);
  const Geodetic where = truth_plane.ToGeodetic(truth * tree);
  EXPECT_LT((g->ToMap(where) - tree).head<2>().norm(), 0.15);
  EXPECT_NEAR(g->ToMap(where).z(), tree.z(), 0.2);
  const Eigen::Vector3d there = truth_plane.ToEnu(g->ToGeodetic(tree));
  EXPECT_LT((there - truth * tree).head<2>().norm(), 0.15);
  EXPECT_NE(g->BriefReport().find("of 200 fixes"), std::string::npos);
}

TEST(GeoreferenceTest, WithoutOutlierRejectionOutliersPullTheFit) {
  GeoreferenceOptions loose;
  loose.outlier_sigmas = 1e6;
  const auto pairs = Walk(0.4, {3, 4, 0}, 0.05, 40.0, /*outliers=*/5, 4);
  absl::StatusOr<Georeference> robust = FitGeoreference(pairs);
  absl::StatusOr<Georeference> plain = FitGeoreference(pairs, loose);
  ASSERT_TRUE(robust.ok() && plain.ok());
  EXPECT_EQ(plain->inliers, 200);
  EXPECT_EQ(robust->inliers, 195);
  EXPECT_LT(robust->rms_m, 0.1);
  EXPECT_GT(plain->rms_m, 0.5);
}

TEST(GeoreferenceTest, ShortTracksAndFewFixesAreRefusedWithTheirNumbers) {
  absl::StatusOr<Georeference> short_track = FitGeoreference(Walk(0.0, {0, 0, 0}, 0.3, 4.0, 0, 5));
  ASSERT_FALSE(short_track.ok());
  EXPECT_EQ(short_track.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_NE(short_track.status().message().find("span only"), std::string::npos);
  auto few = Walk(0.0, {0, 0, 0}, 0.3, 40.0, 0, 6);
  few.resize(5);
  absl::StatusOr<Georeference> too_few = FitGeoreference(few);
  ASSERT_FALSE(too_few.ok());
  EXPECT_NE(too_few.status().message().find("only 5 GPS fixes"), std::string::npos);
  GeoreferenceOptions bad;
  bad.min_fixes = 2;
  EXPECT_EQ(FitGeoreference(few, bad).status().code(), absl::StatusCode::kInvalidArgument);
  bad = {};
  bad.outlier_sigmas = 0;
  EXPECT_FALSE(bad.Validate().ok());
}

}  // namespace
}  // namespace orchard::geometry
