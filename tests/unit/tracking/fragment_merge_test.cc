#include "tracking/fragment_merge.h"

#include <gtest/gtest.h>

#include <cmath>

#include "tests/unit/tracking/test_tracks.h"

namespace orchard::tracking {
namespace {

struct Scene {
  std::vector<Track> tracks;
  std::vector<std::optional<Eigen::Vector3d>> centers;
  std::vector<bool> is_short;
  void Add(Track track, std::optional<Eigen::Vector3d> center, bool short_track) {
    tracks.push_back(std::move(track));
    centers.push_back(center);
    is_short.push_back(short_track);
  }
};

TEST(FragmentMergeTest, ShortTracksJoinTheirNearestNeighbour) {
  Scene scene;
  // 0, 1: one small fruit, two frames from each pass, 2 cm apart.
  scene.Add(TrackOver(5, 10, 11), Eigen::Vector3d(0.0, 0.0, 0.0), true);
  scene.Add(TrackOver(6, 150, 151), Eigen::Vector3d(0.02, 0.0, 0.0), true);
  // 2: a counted track 3 cm from 0 (3.6 cm from 1), its frames apart: the group {0, 1} joins it.
  scene.Add(TrackOver(7, 60, 70), Eigen::Vector3d(0.0, 0.03, 0.0), false);
  // 3: a counted track 1 cm from 2: two counted tracks are no candidates.
  scene.Add(TrackOver(8, 200, 210), Eigen::Vector3d(0.0, 0.04, 0.0), false);
  // 4: a fragment sharing a frame with 0, on top of it; 5: a fragment far from everything;
  // 6: one without points.
  scene.Add(TrackOver(9, 11, 12), Eigen::Vector3d(0.0, 0.0, 0.001), true);
  scene.Add(TrackOver(10, 300, 301), Eigen::Vector3d(1.0, 0.0, 0.0), true);
  scene.Add(TrackOver(11, 400, 401), std::nullopt, true);

  FragmentMergeOptions options;
  options.max_distance_m = 0.035;
  absl::StatusOr<FragmentMergeResult> result =
      GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(result.ok()) << result.status();
  const std::vector<std::vector<int>> expected = {{0, 1, 2}, {3}, {4}, {5}, {6}};
  EXPECT_EQ(result->groups, expected);
  EXPECT_EQ(result->merges, 2);
  EXPECT_EQ(result->merges_blocked, 3);  // 4 (frame 11) with 0, then 1 and 2 of its group

  options.max_distance_m = 0.0;
  result = GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(result.ok());
  EXPECT_EQ(result->groups.size(), scene.tracks.size());
  EXPECT_EQ(result->merges, 0);
}

TEST(FragmentMergeTest, TwoCountedTracksNeverJoinThroughAFragment) {
  Scene scene;
  scene.Add(TrackOver(1, 0, 5), Eigen::Vector3d(0.0, 0.0, 0.0), false);
  scene.Add(TrackOver(2, 10, 15), Eigen::Vector3d(0.02, 0.0, 0.0), false);
  scene.Add(TrackOver(3, 20, 21), Eigen::Vector3d(0.01, 0.0, 0.0), true);
  FragmentMergeOptions options;
  options.max_distance_m = 0.05;
  const absl::StatusOr<FragmentMergeResult> result =
      GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(result.ok());
  const std::vector<std::vector<int>> expected = {{0, 2}, {1}};
  EXPECT_EQ(result->groups, expected);
  EXPECT_EQ(result->merges, 1);
  EXPECT_EQ(result->merges_blocked, 1);
}

TEST(FragmentMergeTest, FragmentsAreShortTracksWithSmallMasks) {
  Track track = TrackOver(1, 0, 1);
  track.observations[0].area_px = 50;   // a disc 7.98 px across
  track.observations[1].area_px = 400;  // 22.57 px
  EXPECT_NEAR(MeanMaskDiameterPx(track), 0.5 * (std::sqrt(200.0 / M_PI) + std::sqrt(1600.0 / M_PI)),
              1e-9);
  EXPECT_EQ(MeanMaskDiameterPx(Track{}), 0.0);
  FragmentMergeOptions options;
  EXPECT_TRUE(IsFragment(track, /*counted=*/false, options));
  EXPECT_FALSE(IsFragment(track, /*counted=*/true, options));
  options.max_mask_px = 10.0;
  EXPECT_FALSE(IsFragment(track, false, options));
  track.observations[1].area_px = 60;
  EXPECT_TRUE(IsFragment(track, false, options));
  options.max_mask_px = -1.0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(FragmentMergeTest, RunsOnlyInSessionsOfSmallMasks) {
  std::vector<Track> tracks = {TrackOver(1, 0, 2), TrackOver(2, 5, 6)};
  const int areas[] = {50, 60, 70, 400, 500};  // median 70 px: a disc 9.44 px across
  int k = 0;
  for (Track& t : tracks) {
    for (fusion::Observation& o : t.observations) o.area_px = areas[k++];
  }
  EXPECT_NEAR(MedianMaskDiameterPx(tracks), std::sqrt(280.0 / M_PI), 1e-9);
  EXPECT_EQ(MedianMaskDiameterPx({}), 0.0);
  FragmentMergeOptions options;
  EXPECT_FALSE(FragmentMergeActive(tracks, options));  // max_distance_m 0: off
  options.max_distance_m = 0.05;
  EXPECT_TRUE(FragmentMergeActive(tracks, options));
  options.max_session_mask_px = 9.0;
  EXPECT_FALSE(FragmentMergeActive(tracks, options));
  options.max_session_mask_px = 10.0;
  EXPECT_TRUE(FragmentMergeActive(tracks, options));
}

TEST(FragmentMergeTest, MedianApparentDiameterIsTheMaskAtItsDepth) {
  std::vector<Track> tracks = {TrackOver(1, 0, 2), TrackOver(2, 5, 6)};
  // Discs 20 px across at 1, 2 and 3 m, one of 40 px at 2 m, one without depth.
  const double depths[] = {1.0, 2.0, 3.0, 2.0, 0.0};
  const int areas[] = {314, 314, 314, 1257, 5000};
  int k = 0;
  for (Track& t : tracks) {
    for (fusion::Observation& o : t.observations) {
      o.depth_m = depths[k];
      o.area_px = areas[k++];
    }
  }
  const double fx = 500.0;
  // Diameters 0.04, 0.08, 0.12, 0.16 m: the median of four is the upper middle one.
  EXPECT_NEAR(MedianApparentDiameterM(tracks, fx), 0.12, 0.001);
  EXPECT_EQ(MedianApparentDiameterM(tracks, 0.0), 0.0);
  EXPECT_EQ(MedianApparentDiameterM({}, fx), 0.0);
}

TEST(FragmentMergeTest, FastCamerasKeepTheirOwnSessionGate) {
  FragmentMergeOptions options;
  options.max_session_mask_px = 0.0;
  options.fast_camera_max_session_mask_px = 12.0;
  EXPECT_EQ(AtFrameRate(options, 5.0, 5.0).max_session_mask_px, 0.0);
  EXPECT_EQ(AtFrameRate(options, 5.03, 5.0).max_session_mask_px, 0.0);  // scatter of 5 Hz
  EXPECT_EQ(AtFrameRate(options, 10.0, 5.0).max_session_mask_px, 12.0);
  EXPECT_EQ(AtFrameRate(options, 10.0, 0.0).max_session_mask_px, 0.0);  // no reference rate
  options.fast_camera_max_session_mask_px = -1.0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(FragmentMergeTest, RejectsBadInput) {
  Scene scene;
  scene.Add(TrackOver(1, 0, 1), Eigen::Vector3d(0.0, 0.0, 0.0), true);
  FragmentMergeOptions options;
  options.max_distance_m = -0.01;
  EXPECT_FALSE(GroupFragments(scene.tracks, scene.centers, scene.is_short, options).ok());
  options.max_distance_m = 0.05;
  scene.is_short.clear();
  EXPECT_FALSE(GroupFragments(scene.tracks, scene.centers, scene.is_short, options).ok());
}

}  // namespace
}  // namespace orchard::tracking
