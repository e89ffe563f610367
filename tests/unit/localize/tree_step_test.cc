#include "localize/tree_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/georeference.h"

namespace orchard::localize {
namespace {

// A voxel-map-like cloud: ground at z = -1.5, trunks (r 5 cm, up to the canopy) with a canopy
// blob each, in the session frame.
std::vector<Eigen::Vector3f> OrchardMap(const std::vector<Eigen::Vector2d>& trunks) {
  std::vector<Eigen::Vector3f> points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const double ground = -1.5;
  for (double x = -2; x <= 6; x += 0.05) {
    for (double y = -6; y <= 2; y += 0.05) points.emplace_back(x, y, ground + 0.005 * u(rng));
  }
  for (const Eigen::Vector2d& t : trunks) {
    for (double z = ground; z < ground + 0.6; z += 0.02) {
      for (int a = 0; a < 24; ++a) {
        const double th = a * 2 * M_PI / 24;
        points.emplace_back(t.x() + 0.05 * std::cos(th), t.y() + 0.05 * std::sin(th), z);
      }
    }
    for (int i = 0; i < 4000; ++i) {
      const Eigen::Vector3f d(u(rng), u(rng), u(rng));
      if (d.norm() > 1.0f) continue;
      points.emplace_back(t.x() + 0.45 * d.x(), t.y() + 0.35 * d.y(), ground + 1.4 + 0.8 * d.z());
    }
  }
  return points;
}

TEST(TreeStepTest, LayoutFromAnotherSessionIsAlignedToTheDetectedTrunks) {
  // The layout as imported (first session's frame): three trees 1 m apart along x.
  TreeLayout layout;
  for (int i = 0; i < 3; ++i) {
    layout.trees.push_back({"T0" + std::to_string(i + 1), "R1", Eigen::Vector3d(i, 0, -1.5)});
  }
  layout.in_session_frame = false;
  // This session's frame: rotated by 13 deg and shifted by 1.5 m, like two simulated visits.
  const Eigen::Rotation2Dd r(13.0 * M_PI / 180.0);
  const Eigen::Vector2d shift(1.2, -1.5);
  std::vector<Eigen::Vector2d> trunks;
  for (const auto& t : layout.trees) trunks.push_back(r * t.position.head<2>() + shift);
  std::vector<Eigen::Vector3d> fruits;
  for (const Eigen::Vector2d& t : trunks) fruits.emplace_back(t.x() + 0.2, t.y() - 0.3, -0.3);

  LocalizeOptions options;
  auto result = AssignFruitTrees(options, OrchardMap(trunks), layout, fruits, trunks[0]);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->source, "imported+aligned");
  EXPECT_EQ(result->trunks_detected, 3);
  EXPECT_EQ(result->fruit_tree, (std::vector<std::string>{"T01", "T02", "T03"}));
}

TEST(TreeStepTest, LayoutInThisSessionsFrameIsUsedAsIs) {
  TreeLayout layout;
  layout.trees.push_back({"A", "R1", Eigen::Vector3d(0, 0, 0)});
  layout.trees.push_back({"B", "R1", Eigen::Vector3d(1, 0, 0)});
  auto result = AssignFruitTrees(LocalizeOptions(), {}, layout,
                                 {Eigen::Vector3d(0.9, 0.2, 1), Eigen::Vector3d(5, 5, 1)},
                                 Eigen::Vector2d::Zero());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->source, "imported");
  EXPECT_EQ(result->fruit_tree, (std::vector<std::string>{"B", ""}));
}

TEST(TreeStepTest, NoLayoutAndNoTrunksLeavesFruitsWithoutTreeAndSaysSo) {
  auto result = AssignFruitTrees(LocalizeOptions(), {}, TreeLayout(), {Eigen::Vector3d(0, 0, 0)},
                                 Eigen::Vector2d::Zero());
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->source, "none");
  EXPECT_EQ(result->fruit_tree, (std::vector<std::string>{""}));
  EXPECT_FALSE(result->warnings.empty());
}

// A session whose map is yawed 70 deg from east and shifted; its GPS reads 0.45 m off.
struct GeoSession {
  geometry::LocalTangentPlane plane{geometry::Geodetic{40.157, -76.307, 110.0}};
  Eigen::Isometry3d enu_from_map = [] {
    Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
    t.linear() =
        Eigen::AngleAxisd(70.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    t.translation() = Eigen::Vector3d(-20.0, 8.0, 1.0);
    return t;
  }();
  geometry::Georeference Fit(const Eigen::Vector3d& bias) const {
    std::vector<geometry::GeoFixPair> pairs;
    for (int i = 0; i < 100; ++i) {
      const Eigen::Vector3d map(-2.0 + 0.2 * i, i % 2 ? 1.5 : 1.4, 0.0);
      pairs.push_back({map, plane.ToGeodetic(enu_from_map * map + bias)});
    }
    absl::StatusOr<geometry::Georeference> g = geometry::FitGeoreference(pairs);
    EXPECT_TRUE(g.ok()) << g.status();
    return *g;
  }
  TreeLayout LatLon(const std::vector<Eigen::Vector2d>& trunks) const {
    TreeLayout layout;
    for (size_t i = 0; i < trunks.size(); ++i) {
      const geometry::Geodetic g =
          plane.ToGeodetic(enu_from_map * Eigen::Vector3d(trunks[i].x(), trunks[i].y(), -1.5));
      layout.geodetic_trees.push_back({"T0" + std::to_string(i + 1), "R1", g});
    }
    return layout;
  }
};

TEST(TreeStepTest, LatLonLayoutIsPlacedByGpsThenAlignedToTheTrunks) {
  const std::vector<Eigen::Vector2d> trunks = {{0, 0}, {1.2, 0}, {2.4, 0}, {3.6, 0}};
  std::vector<Eigen::Vector3d> fruits;
  for (const Eigen::Vector2d& t : trunks) fruits.emplace_back(t.x() + 0.1, t.y() - 0.4, -0.3);
  const GeoSession session;
  // The GPS reads 0.45 m along the row off.
  const geometry::Georeference georeference =
      session.Fit(session.enu_from_map.linear() * Eigen::Vector3d(0.45, 0.0, 0.0));
  LocalizeOptions options;
  auto result = AssignFruitTrees(options, OrchardMap(trunks), session.LatLon(trunks), fruits,
                                 Eigen::Vector2d::Zero(), &georeference);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->source, "imported+gps+aligned");
  EXPECT_EQ(result->fruit_tree, (std::vector<std::string>{"T01", "T02", "T03", "T04"}));
  ASSERT_EQ(result->trees.size(), 4u);
  EXPECT_LT((result->trees[1].position.head<2>() - trunks[1]).norm(), 0.05);

  // Without trunks the GPS placement is used alone, off by its error, and says so.
  auto alone = AssignFruitTrees(options, {}, session.LatLon(trunks), fruits,
                                Eigen::Vector2d::Zero(), &georeference);
  ASSERT_TRUE(alone.ok()) << alone.status();
  EXPECT_EQ(alone->source, "imported+gps");
  ASSERT_EQ(alone->trees.size(), 4u);
  EXPECT_NEAR((alone->trees[1].position.head<2>() - trunks[1]).norm(), 0.45, 0.05);
  ASSERT_FALSE(alone->warnings.empty());
  EXPECT_NE(alone->warnings.back().find("placed by GPS alone"), std::string::npos);
}

// A layout in the first session's frame, this session walked from the other end (180 deg):
// the multi-start alignment (yaws up to 20 deg) cannot find it, the GPS placement can.
TEST(TreeStepTest, LayoutOfAGeoreferencedFirstSessionIsPlacedByGpsWhateverTheHeading) {
  const std::vector<Eigen::Vector2d> trunks = {{0, 0}, {1.2, 0}, {2.4, 0}, {3.6, 0}};
  std::vector<Eigen::Vector3d> fruits;
  for (const Eigen::Vector2d& t : trunks) fruits.emplace_back(t.x() + 0.1, t.y() - 0.4, -0.3);
  const GeoSession session;
  TreeLayout layout = session.LatLon(trunks);  // the first session's georeference applied
  const Eigen::Rotation2Dd reversed(M_PI);
  for (size_t i = 0; i < trunks.size(); ++i) {
    const Eigen::Vector2d first = reversed * trunks[i] + Eigen::Vector2d(3.0, 0.5);
    layout.trees.push_back({layout.geodetic_trees[i].id, "R1", {first.x(), first.y(), -1.5}});
  }
  layout.in_session_frame = false;
  const geometry::Georeference georeference = session.Fit(Eigen::Vector3d(0.2, -0.3, 0.0));
  auto placed = AssignFruitTrees(LocalizeOptions(), OrchardMap(trunks), layout, fruits,
                                 Eigen::Vector2d::Zero(), &georeference);
  ASSERT_TRUE(placed.ok()) << placed.status();
  EXPECT_EQ(placed->source, "imported+gps+aligned");
  EXPECT_EQ(placed->fruit_tree, (std::vector<std::string>{"T01", "T02", "T03", "T04"}));

  auto without_gps = AssignFruitTrees(LocalizeOptions(), OrchardMap(trunks), layout, fruits,
                                      Eigen::Vector2d::Zero(), nullptr, "no GPS fixes");
  ASSERT_TRUE(without_gps.ok()) << without_gps.status();
  // Without GPS the symmetric row aligns back to front: every id is wrong.
  EXPECT_EQ(without_gps->source, "imported+aligned");
  EXPECT_EQ(without_gps->fruit_tree, (std::vector<std::string>{"T04", "T03", "T02", "T01"}));
}

TEST(TreeStepTest, LatLonLayoutWithoutGpsFallsBackToTrunksAndSaysWhy) {
  const std::vector<Eigen::Vector2d> trunks = {{0, 0}, {1.2, 0}, {2.4, 0}};
  const GeoSession session;
  auto result = AssignFruitTrees(LocalizeOptions(), OrchardMap(trunks), session.LatLon(trunks),
                                 {Eigen::Vector3d(1.2, -0.3, -0.3)}, Eigen::Vector2d::Zero(),
                                 nullptr, "the bag has no GPS fixes");
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->source, "detected");
  ASSERT_FALSE(result->warnings.empty());
  EXPECT_NE(result->warnings.front().find("only lat/lon positions"), std::string::npos);
  EXPECT_NE(result->warnings.front().find("the bag has no GPS fixes"), std::string::npos);
}

}  // namespace
}  // namespace orchard::localize
