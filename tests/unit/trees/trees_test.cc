#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cstdio>
#include <random>

#include "trees/layout_alignment.h"
#include "trees/tree_assignment.h"
#include "trees/tree_layout.h"
#include "trees/trunk_detection.h"

namespace orchard::trees {
namespace {

// world_from_odom of session 0 of `orchard-sim --scenario tiny --seed 3` (ground_truth.json).
Eigen::Isometry3d TinyWorldFromOdom() {
  Eigen::Matrix4d m;
  m << -0.030814822, -0.999525111, 0.0, -0.702341098, 0.999525111, -0.030814822, 0.0, -1.914337893,
      0.0, 0.0, 1.0, 1.532157041, 0.0, 0.0, 0.0, 1.0;
  return Eigen::Isometry3d(m);
}

// The simulator's layout: tree i of row r near (i, 3.5 r, 0) in the world, ids T01.. row-major;
// posts at x = -0.5, 4.5, ..., per_row - 0.5.
struct Orchard {
  std::vector<TreeLayoutEntry> trees;  // map frame
  std::vector<Eigen::Vector3d> posts;  // map frame
  std::vector<Eigen::Vector3f> points;
};

Orchard MakeOrchard(int rows, int per_row, const Eigen::Isometry3d& map_from_world, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Orchard orchard;
  const auto ground_z = [](double x, double y) { return 0.03 * x - 0.02 * y; };
  const auto add = [&](const Eigen::Vector3d& world) {
    orchard.points.push_back(
        (map_from_world * (world + 0.01 * Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng))))
            .cast<float>());
  };
  std::vector<Eigen::Vector3d> trunks, posts;
  for (int r = 0; r < rows; ++r) {
    for (int i = 0; i < per_row; ++i) {
      const double x = i + 0.04 * gauss(rng), y = 3.5 * r + 0.03 * gauss(rng);
      trunks.emplace_back(x, y, ground_z(x, y));
      char id[8];
      std::snprintf(id, sizeof(id), "T%02d", r * per_row + i + 1);
      orchard.trees.push_back({id, "R" + std::to_string(r + 1), map_from_world * trunks.back()});
    }
    for (int i = 0; i <= per_row; i += 5) posts.emplace_back(i - 0.5, 3.5 * r, 0.0);
    if (posts.back().x() < per_row - 0.5 - 1e-9) posts.emplace_back(per_row - 0.5, 3.5 * r, 0.0);
  }
  for (Eigen::Vector3d& p : posts) {
    p.z() = ground_z(p.x(), p.y());
    orchard.posts.push_back(map_from_world * p);
  }
  for (double x = -1.5; x < per_row + 0.5; x += 0.03) {
    for (double y = -1.5; y < 3.5 * (rows - 1) + 1.5; y += 0.03) add({x, y, ground_z(x, y)});
  }
  const auto cylinder = [&](const Eigen::Vector3d& base, double radius, double height) {
    for (double z = 0.0; z < height; z += 0.015) {
      for (double a = 0.0; a < 2.0 * M_PI; a += 0.3) {
        add(base + Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), z));
      }
    }
  };
  for (const Eigen::Vector3d& t : trunks) {
    cylinder(t, 0.05, 1.2);
    // The simulator's spindle canopy surface (0.55 m radius at its widest, 0.75 as deep across),
    // from 0.5 m to 3.2 m.
    for (int k = 0; k < 6000; ++k) {
      const double z = 0.5 + 2.7 * u(rng), q = (z - 0.5) / 2.7, a = 2.0 * M_PI * u(rng);
      const double radius = 0.55 * std::min(1.0, 0.4 + 4.0 * q) * (1.0 - 0.75 * q);
      add(t + Eigen::Vector3d(radius * std::cos(a), 0.75 * radius * std::sin(a), z));
    }
  }
  for (const Eigen::Vector3d& p : posts) cylinder(p, 0.05, 3.0);
  for (int r = 0; r < rows; ++r) {  // wires, and low clutter (grass tufts, fallen fruit)
    for (const double z : {1.0, 1.8, 2.6}) {
      for (double x = -0.5; x < per_row - 0.5; x += 0.05) add({x, 3.5 * r, z + ground_z(x, 0)});
    }
  }
  for (int k = 0; k < 300; ++k) {
    const double x = -1.0 + (per_row + 1.0) * u(rng), y = -1.0 + 3.5 * rows * u(rng);
    add({x, y, ground_z(x, y) + 0.12 * u(rng)});
  }
  return orchard;
}

double NearestDistance(const Eigen::Vector3d& p, const std::vector<Eigen::Vector3d>& set) {
  double best = 1e9;
  for (const Eigen::Vector3d& q : set) best = std::min(best, (p - q).head<2>().norm());
  return best;
}

std::vector<Eigen::Vector3d> Positions(const std::vector<TreeLayoutEntry>& layout) {
  std::vector<Eigen::Vector3d> out;
  for (const TreeLayoutEntry& t : layout) out.push_back(t.position);
  return out;
}

TEST(LayoutTest, NamesTheTinyScenarioTreesLikeTheSimulator) {
  // ground_truth.json trees of tiny seed 3 (world), seen in each session's odometry frame.
  const std::vector<Eigen::Vector3d> world = {
      {0.113008, -0.04598, 0.0}, {1.009388, 0.032419, 0.0}, {1.981158, -0.002671, 0.0}};
  Eigen::Matrix4d m1;
  m1 << 0.137914912, -0.990444081, 0.0, -1.286519201, 0.990444081, 0.137914912, 0.0, -1.842892129,
      0.0, 0.0, 1.0, 1.519596856, 0.0, 0.0, 0.0, 1.0;
  for (const Eigen::Isometry3d& world_from_odom : {TinyWorldFromOdom(), Eigen::Isometry3d(m1)}) {
    std::vector<Eigen::Vector3d> odom = {world_from_odom.inverse() * world[2],
                                         world_from_odom.inverse() * world[0],
                                         world_from_odom.inverse() * world[1]};
    const auto layout = LayoutFromTrunks(odom);
    ASSERT_TRUE(layout.ok()) << layout.status();
    ASSERT_EQ(layout->size(), 3u);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ((*layout)[i].id, "T0" + std::to_string(i + 1));
      EXPECT_EQ((*layout)[i].row, "R1");
      EXPECT_LT(((*layout)[i].position - world_from_odom.inverse() * world[i]).norm(), 1e-9);
    }
  }
}

TEST(LayoutTest, TwoRowsAreSplitAndNumberedRowMajor) {
  const Orchard orchard = MakeOrchard(2, 12, TinyWorldFromOdom().inverse(), 1);
  std::vector<Eigen::Vector3d> shuffled = Positions(orchard.trees);
  std::shuffle(shuffled.begin(), shuffled.end(), std::mt19937_64(4));
  const auto layout = LayoutFromTrunks(shuffled);
  ASSERT_TRUE(layout.ok());
  ASSERT_EQ(layout->size(), orchard.trees.size());
  for (size_t i = 0; i < layout->size(); ++i) {
    EXPECT_EQ((*layout)[i].id, orchard.trees[i].id);
    EXPECT_EQ((*layout)[i].row, orchard.trees[i].row);
    EXPECT_LT(((*layout)[i].position - orchard.trees[i].position).norm(), 1e-9);
  }
  EXPECT_TRUE(LayoutFromTrunks({}).ok());
  LayoutOptions bad;
  bad.row_gap_m = 0.0;
  EXPECT_FALSE(LayoutFromTrunks(shuffled, bad).ok());
}

TEST(TrunkDetectionTest, FindsTrunksAndTellsPostsApart) {
  const Orchard orchard = MakeOrchard(2, 10, TinyWorldFromOdom().inverse(), 2);
  const auto detection = DetectTrunks(orchard.points);
  ASSERT_TRUE(detection.ok()) << detection.status();
  std::printf("%zu map points, %d slice points, %d clusters (%d rejected): %zu trunks, %zu posts\n",
              orchard.points.size(), detection->slice_points, detection->clusters,
              detection->rejected_clusters, detection->trunks.size(), detection->posts.size());
  const std::vector<Eigen::Vector3d> truth = Positions(orchard.trees);
  for (const auto* set : {&detection->posts}) {
    for (const DetectedTrunk& t : *set) {
      std::printf("  %s canopy %d%s, tree %.2f m, post %.2f m away\n",
                  t.is_post ? "post " : "trunk", t.canopy_points,
                  t.off_lattice ? " off-lattice" : "", NearestDistance(t.position, truth),
                  NearestDistance(t.position, orchard.posts));
    }
  }
  ASSERT_EQ(detection->trunks.size(), truth.size());
  ASSERT_EQ(detection->posts.size(), orchard.posts.size());
  double worst = 0.0;
  for (const DetectedTrunk& t : detection->trunks) {
    const double d = NearestDistance(t.position, truth);
    worst = std::max(worst, d);
    EXPECT_NEAR(t.radius_m, 0.05, 0.02);
    EXPECT_FALSE(t.is_post);
  }
  for (const DetectedTrunk& p : detection->posts) {
    EXPECT_LT(NearestDistance(p.position, orchard.posts), 0.02);
  }
  std::printf("worst trunk position error %.1f mm\n", 1000.0 * worst);
  EXPECT_LT(worst, 0.02);
  // Ground height under the trunks (the map's ground is at odometry z = -1.53, tilted).
  for (const DetectedTrunk& t : detection->trunks) {
    TreeLayoutEntry nearest;
    double best = 1e9;
    for (const TreeLayoutEntry& e : orchard.trees) {
      const double d = (e.position - t.position).head<2>().norm();
      if (d < best) best = d, nearest = e;
    }
    EXPECT_NEAR(t.position.z(), nearest.position.z(), 0.03);
  }

  std::vector<Eigen::Vector3d> found;
  for (const DetectedTrunk& t : detection->trunks) found.push_back(t.position);
  const auto layout = LayoutFromTrunks(found);
  ASSERT_TRUE(layout.ok());
  for (size_t i = 0; i < layout->size(); ++i) {
    EXPECT_EQ((*layout)[i].id, orchard.trees[i].id);
    EXPECT_LT(((*layout)[i].position - orchard.trees[i].position).head<2>().norm(), 0.02);
  }
}

// The tiny scenario: three trees and a post at each row end, half a spacing out. Too few
// candidates for the gaps alone to give the spacing (half of them are half a spacing): the
// canopy cue must tell the posts apart, and the lattice must not take them for trees.
TEST(TrunkDetectionTest, ThreeTreesAndTheirEndPosts) {
  const Orchard orchard = MakeOrchard(1, 3, TinyWorldFromOdom().inverse(), 5);
  const auto detection = DetectTrunks(orchard.points);
  ASSERT_TRUE(detection.ok()) << detection.status();
  const std::vector<Eigen::Vector3d> truth = Positions(orchard.trees);
  ASSERT_EQ(detection->trunks.size(), 3u);
  ASSERT_EQ(detection->posts.size(), 2u);
  for (const DetectedTrunk& t : detection->trunks) {
    EXPECT_LT(NearestDistance(t.position, truth), 0.02);
  }
  for (const DetectedTrunk& p : detection->posts) {
    EXPECT_LT(NearestDistance(p.position, orchard.posts), 0.02);
  }
}

TEST(TrunkDetectionTest, EmptyAndInvalid) {
  const auto empty = DetectTrunks({});
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->trunks.empty());
  TrunkOptions bad;
  bad.slice_min_m = 0.5;
  bad.slice_max_m = 0.4;
  EXPECT_FALSE(DetectTrunks({}, bad).ok());
}

TEST(AssignTreesTest, NearestTrunkWithinTheGate) {
  const Orchard orchard = MakeOrchard(2, 5, Eigen::Isometry3d::Identity(), 3);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Eigen::Vector3d> fruits;
  std::vector<int> truth;
  for (size_t t = 0; t < orchard.trees.size(); ++t) {
    for (int k = 0; k < 10; ++k) {
      fruits.push_back(orchard.trees[t].position +
                       Eigen::Vector3d(0.4 * u(rng), 0.4 * u(rng), 1.5 + u(rng)));
      truth.push_back(static_cast<int>(t));
    }
  }
  fruits.emplace_back(2.0, 1.75, 1.5);  // between the rows
  truth.push_back(kUnassigned);
  const auto assigned = AssignTrees(fruits, orchard.trees, {0.8});
  ASSERT_TRUE(assigned.ok());
  EXPECT_EQ(*assigned, truth);
  EXPECT_FALSE(AssignTrees(fruits, orchard.trees, {0.0}).ok());
  const auto none = AssignTrees(fruits, {}, {});
  ASSERT_TRUE(none.ok());
  for (const int a : *none) EXPECT_EQ(a, kUnassigned);
}

TEST(AlignLayoutTest, RecoversARigidOffset) {
  const Orchard orchard = MakeOrchard(2, 10, Eigen::Isometry3d::Identity(), 6);
  std::vector<Eigen::Vector3d> detected = Positions(orchard.trees);
  std::mt19937_64 rng(8);
  std::normal_distribution<double> gauss(0.0, 0.01);
  for (Eigen::Vector3d& p : detected) p += Eigen::Vector3d(gauss(rng), gauss(rng), 0.0);
  detected.erase(detected.begin() + 7);  // a trunk not detected
  // The imported layout: the truth seen in a frame moved by (0.25, -0.2) m and 3 degrees.
  Eigen::Isometry2d offset = Eigen::Isometry2d::Identity();
  offset.linear() = Eigen::Rotation2Dd(3.0 * M_PI / 180.0).toRotationMatrix();
  offset.translation() = Eigen::Vector2d(0.25, -0.2);
  std::vector<TreeLayoutEntry> imported = orchard.trees;
  for (TreeLayoutEntry& t : imported) t.position.head<2>() = offset * t.position.head<2>();
  const auto aligned = AlignLayoutToTrunks(imported, detected);
  ASSERT_TRUE(aligned.ok()) << aligned.status();
  std::printf("alignment: yaw %.3f deg, t (%.3f, %.3f), rms %.1f mm, %d matches, %d iterations\n",
              aligned->yaw * 180.0 / M_PI, aligned->x, aligned->y, 1000.0 * aligned->rms_m,
              aligned->matches, aligned->iterations);
  EXPECT_TRUE(aligned->converged);
  EXPECT_EQ(aligned->matches, 19);
  EXPECT_EQ(aligned->matched_trunk[7], -1);
  EXPECT_LT(aligned->rms_m, 0.02);
  EXPECT_NEAR(aligned->yaw, -3.0 * M_PI / 180.0, 0.003);
  for (size_t i = 0; i < imported.size(); ++i) {
    EXPECT_LT((aligned->aligned[i].position - orchard.trees[i].position).norm(), 0.02);
  }
  AlignOptions tight;
  tight.gate_m = 0.05;
  EXPECT_FALSE(AlignLayoutToTrunks(imported, detected, tight).ok());
}

}  // namespace
}  // namespace orchard::trees
