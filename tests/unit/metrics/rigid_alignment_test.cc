#include "metrics/rigid_alignment.h"

#include <gtest/gtest.h>

#include <random>

namespace orchard::metrics {
namespace {

TEST(RigidAlignmentTest, RecoversAKnownTransform) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  truth.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 0.5).normalized()));
  truth.pretranslate(Eigen::Vector3d(10, -4, 0.3));
  std::vector<Eigen::Vector3d> source, target;
  for (int i = 0; i < 20; ++i) {
    source.emplace_back(u(rng), u(rng), u(rng));
    target.push_back(truth * source.back());
  }
  const absl::StatusOr<RigidFit> fit = FitRigidTransform(source, target, 0.01);
  ASSERT_TRUE(fit.ok());
  EXPECT_TRUE(fit->rotation_fitted);
  EXPECT_EQ(fit->pairs, 20);
  EXPECT_TRUE(fit->target_from_source.matrix().isApprox(truth.matrix(), 1e-9));
  EXPECT_LT(fit->rms_m, 1e-9);
}

TEST(RigidAlignmentTest, NeverReflects) {
  // A mirrored copy: the best rotation is not the reflection that would fit exactly.
  std::vector<Eigen::Vector3d> source = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<Eigen::Vector3d> target;
  for (const auto& p : source) target.emplace_back(p.x(), p.y(), -p.z());
  const absl::StatusOr<RigidFit> fit = FitRigidTransform(source, target, 0.01);
  ASSERT_TRUE(fit.ok());
  EXPECT_NEAR(fit->target_from_source.rotation().determinant(), 1.0, 1e-9);
  EXPECT_GT(fit->rms_m, 0.1);
}

TEST(RigidAlignmentTest, CollinearPointsFitATranslationOnly) {
  std::vector<Eigen::Vector3d> source = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
  std::vector<Eigen::Vector3d> target;
  for (const auto& p : source) target.push_back(p + Eigen::Vector3d(0.1, 0.2, 0.3));
  const absl::StatusOr<RigidFit> fit = FitRigidTransform(source, target, 0.05);
  ASSERT_TRUE(fit.ok());
  EXPECT_FALSE(fit->rotation_fitted);
  EXPECT_TRUE(fit->target_from_source.rotation().isIdentity(1e-12));
  EXPECT_TRUE(fit->target_from_source.translation().isApprox(Eigen::Vector3d(0.1, 0.2, 0.3)));
  // One pair: translation too.
  const absl::StatusOr<RigidFit> one = FitRigidTransform({{1, 1, 1}}, {{2, 2, 2}}, 0.05);
  ASSERT_TRUE(one.ok());
  EXPECT_FALSE(one->rotation_fitted);
  EXPECT_TRUE(one->target_from_source.translation().isApprox(Eigen::Vector3d(1, 1, 1)));
}

TEST(RigidAlignmentTest, BadInput) {
  EXPECT_FALSE(FitRigidTransform({}, {}, 0.01).ok());
  EXPECT_FALSE(FitRigidTransform({{0, 0, 0}}, {}, 0.01).ok());
}

}  // namespace
}  // namespace orchard::metrics
