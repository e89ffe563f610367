#include "tracking/fragment_merge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <vector>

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

// Observations [first, last] of `track` see the fruit's surface at `centroid`.
void SeeAt(Track& track, int64_t first, int64_t last, const Eigen::Vector3d& centroid) {
  for (fusion::Observation& o : track.observations) {
    if (o.frame < first || o.frame > last) continue;
    o.centroid_map = centroid;
    o.points_map = {centroid.cast<float>()};
  }
}

TEST(FragmentMergeTest, NearestInTimeJoinsTheFruitSeenFromTheSameSide) {
  Scene scene;
  // 0: fruit A's counted track, its front (y = 0) in frames 10-19, its back (y = 6 cm) from the
  // other side in 150-159: its mean centroid lies 3 cm behind the front.
  Track a = TrackOver(1, 10, 19);
  for (const fusion::Observation& o : TrackOver(1, 150, 159).observations) {
    a.observations.push_back(o);
  }
  SeeAt(a, 10, 19, Eigen::Vector3d(0.0, 0.0, 0.0));
  SeeAt(a, 150, 159, Eigen::Vector3d(0.0, 0.06, 0.0));
  scene.Add(a, Eigen::Vector3d(0.0, 0.03, 0.0), false);
  // 1: its neighbour B, seen in 30-40 only, 2.5 cm beside A's front.
  Track b = TrackOver(2, 30, 40);
  SeeAt(b, 30, 40, Eigen::Vector3d(0.025, 0.0, 0.0));
  scene.Add(b, Eigen::Vector3d(0.025, 0.0, 0.0), false);
  // 2: a fragment of A's front in frames 20-21, right after A's track broke.
  Track f = TrackOver(3, 20, 21);
  SeeAt(f, 20, 21, Eigen::Vector3d(0.0, 0.0, 0.0));
  scene.Add(f, Eigen::Vector3d(0.0, 0.0, 0.0), true);

  FragmentMergeOptions options;
  options.max_distance_m = 0.05;
  absl::StatusOr<FragmentMergeResult> by_mean =
      GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(by_mean.ok());
  EXPECT_EQ(by_mean->groups, (std::vector<std::vector<int>>{{0}, {1, 2}}));  // B is nearer
  options.nearest_in_time = true;
  absl::StatusOr<FragmentMergeResult> in_time =
      GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(in_time.ok());
  EXPECT_EQ(in_time->groups, (std::vector<std::vector<int>>{{0, 2}, {1}}));
  // Within reach of the means but not of the nearest observations: no merge.
  options.max_distance_m = 0.031;
  SeeAt(scene.tracks[2], 20, 21, Eigen::Vector3d(0.0, -0.035, 0.0));
  scene.centers[2] = Eigen::Vector3d(0.0, 0.0, 0.0);
  in_time = GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(in_time.ok());
  EXPECT_EQ(in_time->merges, 0);
}

// A 640 x 480 camera with fx = fy = 500 looking along map +z from (0.01 f, 0, 0) in frame f.
struct Walk {
  geometry::CameraModel camera{640, 480, 500.0, 500.0, 320.0, 240.0};
  std::vector<fusion::CameraView> views;
  Walk() {
    for (int64_t f = 0; f < 40; ++f) {
      fusion::CameraView v;
      v.frame = f;
      v.map_from_camera.translation() = Eigen::Vector3d(0.01 * f, 0.0, 0.0);
      views.push_back(v);
    }
  }
  // The track's masks are centred on `fruit`; its LiDAR centroids at `centroid`.
  void SeeFruit(Track& track, const Eigen::Vector3d& fruit, const Eigen::Vector3d& centroid) {
    for (fusion::Observation& o : track.observations) {
      const Eigen::Vector3d c = views[o.frame].map_from_camera.inverse() * fruit;
      o.pixel_centroid = *geometry::Project(camera, c);
      o.centroid_map = centroid;
      o.points_map = {centroid.cast<float>()};
    }
  }
};

TEST(FragmentMergeTest, LateralOffsetIsThePixelOffsetAtTheProjectedDepth) {
  Walk walk;
  Track seen = TrackOver(1, 3, 5);
  walk.SeeFruit(seen, Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d(0.0, 0.0, 1.5));
  seen.observations[2].pixel_centroid.x() += 50.0;  // one stray mask: the median ignores it
  const std::optional<double> offset =
      MedianLateralOffsetM(walk.camera, walk.views, seen, Eigen::Vector3d(0.02, 0.0, 1.5));
  ASSERT_TRUE(offset.has_value());
  EXPECT_NEAR(*offset, 0.02, 1e-9);
  // A point on the mask's ray, twice as deep: no lateral offset, though 1.5 m off in depth.
  Track one = TrackOver(2, 3, 3);
  walk.SeeFruit(one, Eigen::Vector3d(0.0, 0.0, 1.5), Eigen::Vector3d(0.0, 0.0, 1.5));
  EXPECT_NEAR(*MedianLateralOffsetM(walk.camera, walk.views, one, Eigen::Vector3d(-0.03, 0.0, 3.0)),
              0.0, 1e-9);
  EXPECT_FALSE(MedianLateralOffsetM(walk.camera, walk.views, seen, Eigen::Vector3d(0.0, 0.0, -1.0))
                   .has_value());  // behind every camera
  EXPECT_FALSE(MedianLateralOffsetM(walk.camera, walk.views, TrackOver(3, 50, 51),
                                    Eigen::Vector3d(0.0, 0.0, 1.5))
                   .has_value());  // frames without views
}

TEST(FragmentMergeTest, IdentityCheckKeepsAFragmentOffItsNeighbour) {
  Walk walk;
  const Eigen::Vector3d a(0.20, 0.0, 1.5), b(0.26, 0.0, 1.5);
  Scene scene;
  // 0: fruit A's counted track; 1: its neighbour B, 6 cm beside it.
  Track ta = TrackOver(1, 0, 9), tb = TrackOver(2, 10, 19);
  walk.SeeFruit(ta, a, a);
  walk.SeeFruit(tb, b, b);
  scene.Add(ta, a, false);
  scene.Add(tb, b, false);
  // 2: a fragment of A whose few LiDAR points landed 4 cm toward B: nearer B by its centroid.
  Track f = TrackOver(3, 25, 26);
  const Eigen::Vector3d scattered = a + Eigen::Vector3d(0.04, 0.0, 0.0);
  walk.SeeFruit(f, a, scattered);
  scene.Add(f, scattered, true);

  FragmentMergeOptions options;
  options.max_distance_m = 0.10;
  absl::StatusOr<FragmentMergeResult> plain =
      GroupFragments(scene.tracks, scene.centers, scene.is_short, options);
  ASSERT_TRUE(plain.ok());
  EXPECT_EQ(plain->groups, (std::vector<std::vector<int>>{{0}, {1, 2}}));
  options.max_lateral_m = 0.02;
  EXPECT_FALSE(GroupFragments(scene.tracks, scene.centers, scene.is_short, options).ok())
      << "the identity check needs the views";
  absl::StatusOr<FragmentMergeResult> checked =
      GroupFragments(scene.tracks, scene.centers, scene.is_short, options, walk.camera, walk.views);
  ASSERT_TRUE(checked.ok()) << checked.status();
  EXPECT_EQ(checked->groups, (std::vector<std::vector<int>>{{0, 2}, {1}}));
  EXPECT_EQ(checked->merges, 1);
  EXPECT_EQ(checked->merges_refused_lateral, 1);
  options.max_lateral_m = 1.5;
  EXPECT_FALSE(options.Validate().ok());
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
