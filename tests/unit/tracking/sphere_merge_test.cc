#include "tracking/sphere_merge.h"

#include <gtest/gtest.h>

#include "tests/unit/tracking/test_tracks.h"

namespace orchard::tracking {
namespace {

constexpr double kFocal = 500.0;

struct Scene {
  std::vector<Track> tracks;
  std::vector<Eigen::Vector3d> centers;
  std::vector<std::optional<double>> diameters;
  void Add(Track track, Eigen::Vector3d center, std::optional<double> diameter) {
    tracks.push_back(std::move(track));
    centers.push_back(center);
    diameters.push_back(diameter);
  }
};

TEST(SphereMergeTest, MergesOverlappingSpheresWithDisjointFrames) {
  Scene scene;
  // 0: the first pass of a 5 cm fruit; 1: its return pass 2 cm off (40 % of the diameter).
  scene.Add(TrackOver(7, 0, 4), {0.0, 0.0, 0.0}, 0.05);
  scene.Add(TrackOver(3, 100, 104), {0.02, 0.0, 0.0}, 0.05);
  // 2: a touching neighbour seen in the return pass, 5 cm away: two fruits.
  scene.Add(TrackOver(9, 110, 114), {0.0, 0.05, 0.0}, 0.05);
  // 3: a track sharing frames with 0, 1 cm away: never the same fruit.
  scene.Add(TrackOver(11, 3, 6), {0.0, 0.0, 0.01}, 0.05);
  // 4: unsized, on top of 0.
  scene.Add(TrackOver(12, 200, 201), {0.0, 0.0, 0.0}, std::nullopt);

  SphereMergeOptions options;
  options.max_distance_fraction = 0.6;
  absl::StatusOr<SphereMergeResult> result =
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::vector<std::vector<int>> expected = {{0, 1}, {2}, {3}, {4}};
  EXPECT_EQ(result->groups, expected);
  EXPECT_EQ(result->merges, 1);
  // 3 is near 1 too (2.2 cm) but shares frames with 0 once 0 and 1 are one group.
  EXPECT_EQ(result->merges_blocked_by_frames, 2);

  options.max_distance_fraction = 0.0;
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->groups.size(), scene.tracks.size());
  EXPECT_EQ(result->merges, 0);
}

// Every observation of `track` with this mask box at this depth.
Track WithMask(Track track, cv::Rect box, double depth_m) {
  for (fusion::Observation& o : track.observations) {
    o.box = box;
    o.depth_m = depth_m;
  }
  return track;
}

TEST(SphereMergeTest, MergesSplitPiecesOfOneFruitInSharedFramesOnlyWhenCloseAndCompact) {
  Scene scene;
  // 0 and 1: two halves of one 5 cm fruit (25 px at 1 m) in the same frames, 1 cm apart.
  scene.Add(WithMask(TrackOver(5, 0, 6), {100, 100, 14, 25}, 1.0), {0.0, 0.0, 0.0}, 0.05);
  scene.Add(WithMask(TrackOver(6, 2, 8), {111, 100, 14, 25}, 1.0), {0.01, 0.0, 0.0}, 0.05);
  // 2: a touching neighbour in the same frames, 2 cm off after estimation error, its mask
  // beside theirs: together they span two fruits.
  scene.Add(WithMask(TrackOver(7, 0, 8), {125, 100, 25, 25}, 1.0), {0.0, 0.02, 0.0}, 0.05);

  SphereMergeOptions options;
  options.max_distance_fraction = 0.5;
  absl::StatusOr<SphereMergeResult> result =
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->merges, 0);
  EXPECT_EQ(result->merges_blocked_by_frames, 3);

  options.max_shared_distance_fraction = 0.6;
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::vector<std::vector<int>> expected = {{0, 1}, {2}};
  EXPECT_EQ(result->groups, expected);
  EXPECT_EQ(result->merges, 1);
  EXPECT_EQ(result->merges_with_shared_frames, 1);
  EXPECT_EQ(result->merges_blocked_by_frames, 2);

  // The shared gate alone (the disjoint one off) still joins the split pieces.
  options.max_distance_fraction = 0.0;
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->groups, expected);

  // Without depth the span is unknown and nothing merges.
  for (Track& t : scene.tracks) t = WithMask(std::move(t), t.observations[0].box, 0.0);
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->merges, 0);
}

TEST(SphereMergeTest, DiameterFloorJoinsPiecesSizedFromTheirPart) {
  Scene scene;
  // 0 and 1: two pieces of one 6 cm fruit, each sized 3 cm from its part, 2.5 cm apart in the
  // same frames (30 px at 1 m); 2-4: whole fruit of 6 cm elsewhere set the session median.
  scene.Add(WithMask(TrackOver(1, 0, 6), {100, 100, 15, 30}, 1.0), {0.0, 0.0, 0.0}, 0.03);
  scene.Add(WithMask(TrackOver(2, 0, 6), {112, 100, 15, 30}, 1.0), {0.025, 0.0, 0.0}, 0.03);
  for (int k = 0; k < 3; ++k) {
    scene.Add(TrackOver(3 + k, 0, 6), {1.0 + k, 0.0, 0.0}, 0.06);
  }
  SphereMergeOptions options;
  options.max_distance_fraction = 0.5;
  options.max_shared_distance_fraction = 0.6;
  absl::StatusOr<SphereMergeResult> result =
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->merges, 0);  // 2.5 cm > 0.6 x 3 cm

  options.diameter_floor = 0.8;  // 4.8 cm: 2.5 cm < 0.6 x 4.8, span 27 px < 1.5 x 4.8 cm
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::vector<std::vector<int>> expected = {{0, 1}, {2}, {3}, {4}};
  EXPECT_EQ(result->groups, expected);
  EXPECT_EQ(result->merges_with_shared_frames, 1);

  options.diameter_floor = 1.5;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(SphereMergeTest, TheOneSphereTestJoinsTracksSharingFramesWithinItsReach) {
  Scene scene;
  // 0 and 1: pieces of one 6 cm fruit, sized 4 cm, 4 cm apart in the same frames, masks
  // 60 px apart (too wide for the span rule); 2: a neighbour 5 cm from 0, sharing frames too;
  // 3: 8 cm from 0, beyond one median diameter; 4-6: whole fruit of 6 cm set the median.
  scene.Add(WithMask(TrackOver(1, 0, 6), {100, 100, 20, 30}, 1.0), {0.0, 0.0, 0.0}, 0.04);
  scene.Add(WithMask(TrackOver(2, 0, 6), {160, 100, 20, 30}, 1.0), {0.04, 0.0, 0.0}, 0.04);
  scene.Add(WithMask(TrackOver(3, 0, 6), {100, 160, 30, 30}, 1.0), {0.0, 0.05, 0.0}, 0.06);
  scene.Add(WithMask(TrackOver(4, 0, 6), {100, 40, 30, 30}, 1.0), {0.0, -0.08, 0.0}, 0.06);
  for (int k = 0; k < 3; ++k) {
    scene.Add(TrackOver(5 + k, 0, 6), {1.0 + k, 0.0, 0.0}, 0.06);
  }
  std::vector<std::pair<int, int>> asked;
  double median_seen = 0.0;
  const OneSphereTest pieces_only = [&](int a, int b, double median_m) {
    asked.emplace_back(std::min(a, b), std::max(a, b));
    median_seen = median_m;
    return std::min(a, b) == 0 && std::max(a, b) == 1;
  };
  SphereMergeOptions options;
  options.max_distance_fraction = 0.5;
  options.max_shared_distance_fraction = 0.6;
  absl::StatusOr<SphereMergeResult> result = GroupOverlappingFruits(
      scene.tracks, scene.centers, scene.diameters, kFocal, options, pieces_only);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->merges, 0);  // off by default
  EXPECT_TRUE(asked.empty());

  options.one_sphere_reach_fraction = 1.0;
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options,
                                  pieces_only);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::vector<std::vector<int>> expected = {{0, 1}, {2}, {3}, {4}, {5}, {6}};
  EXPECT_EQ(result->groups, expected);
  EXPECT_EQ(result->merges_by_one_sphere, 1);
  EXPECT_EQ(result->merges_with_shared_frames, 1);
  EXPECT_DOUBLE_EQ(median_seen, 0.06);
  // Asked about the pairs within 6 cm only: 0-1 (4 cm), 0-2 (5 cm), 1-2 (6.4 cm: no).
  EXPECT_EQ(asked, (std::vector<std::pair<int, int>>{{0, 1}, {0, 2}}));

  // Without a test, nothing merges by it.
  result = GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options);
  ASSERT_TRUE(result.ok()) << result.status();
  EXPECT_EQ(result->merges, 0);

  options.one_sphere_reach_fraction = 2.5;
  EXPECT_FALSE(options.Validate().ok());
  options.one_sphere_reach_fraction = 1.0;
  options.one_sphere_max_rms_ratio = 0.0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(SphereMergeTest, RejectsBadInput) {
  Scene scene;
  scene.Add(TrackOver(1, 0, 1), {0.0, 0.0, 0.0}, 0.05);
  SphereMergeOptions options;
  options.max_distance_fraction = 1.5;
  EXPECT_FALSE(
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options).ok());
  options.max_distance_fraction = 0.5;
  options.max_shared_distance_fraction = -0.1;
  EXPECT_FALSE(
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options).ok());
  options.max_shared_distance_fraction = 0.0;
  EXPECT_FALSE(
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, 0.0, options).ok());
  scene.centers.clear();
  EXPECT_FALSE(
      GroupOverlappingFruits(scene.tracks, scene.centers, scene.diameters, kFocal, options).ok());
}

TEST(SphereMergeTest, MergedTrackIsFrameSortedWithTheSmallestId) {
  std::vector<Track> members;
  members.push_back(TrackOver(8, 10, 11));
  members.push_back(TrackOver(4, 0, 2));
  const Track merged = MergeTracks(std::move(members));
  EXPECT_EQ(merged.id, 4);
  EXPECT_EQ(FrameSet(merged), (std::vector<int64_t>{0, 1, 2, 10, 11}));
  EXPECT_TRUE(MergeTracks({}).empty());
}

}  // namespace
}  // namespace orchard::tracking
