#include "tracking/frame_tracker.h"

#include <gtest/gtest.h>

#include <map>
#include <set>

#include "synthetic_scene.h"
#include "tracking/count_rule.h"

namespace orchard::tracking {
namespace {

using testing::MakeWalk;
using testing::Sphere;
using testing::TestCamera;
using testing::Walk;

std::vector<Sphere> Orchard() {
  return {{{0.00, -0.25, 1.20}, 0.035}, {{0.20, 0.10, 1.25}, 0.035}, {{0.45, 0.30, 1.15}, 0.040},
          {{0.70, -0.05, 1.20}, 0.030}, {{0.90, 0.20, 1.30}, 0.035}, {{1.10, -0.30, 1.20}, 0.035}};
}

bool Missed(int fruit, int frame) {
  const uint32_t h =
      static_cast<uint32_t>(fruit * 2654435761u) ^ static_cast<uint32_t>(frame * 40503u + 977u);
  return (h * 2246822519u >> 16) % 10 == 0;
}

std::vector<Track> RunTracker(const Walk& walk, const TrackerOptions& options,
                              TrackerStats* stats = nullptr) {
  FrameTracker tracker(options);
  const geometry::CameraModel camera = TestCamera();
  for (size_t f = 0; f < walk.views.size(); ++f) {
    EXPECT_TRUE(tracker.Step(camera, walk.views[f], walk.observations[f]).ok());
  }
  if (stats != nullptr) *stats = tracker.stats();
  return tracker.Finish();
}

// The fruit of every observation of the track; fails the test when the track mixes fruits.
int FruitOf(const Track& track, const Walk& walk) {
  std::set<int> fruits;
  for (const fusion::Observation& o : track.observations) {
    fruits.insert(walk.truth[o.frame][o.instance]);
  }
  EXPECT_EQ(fruits.size(), 1u) << "track " << track.id << " mixes fruits";
  return *fruits.begin();
}

// Frames where each fruit was observed.
std::map<int, std::vector<int64_t>> ObservedFrames(const Walk& walk) {
  std::map<int, std::vector<int64_t>> frames;
  for (size_t f = 0; f < walk.truth.size(); ++f) {
    for (int fruit : walk.truth[f]) frames[fruit].push_back(static_cast<int64_t>(f));
  }
  return frames;
}

// Tracks a fruit must split into when gaps of more than `max_missed` frames end tracks.
int ExpectedTracks(const std::vector<int64_t>& frames, int max_missed) {
  int tracks = frames.empty() ? 0 : 1;
  for (size_t k = 1; k < frames.size(); ++k) {
    if (frames[k] - frames[k - 1] - 1 > max_missed) ++tracks;
  }
  return tracks;
}

TEST(FrameTrackerTest, CleanWalkGivesOneTrackPerFruitWithStableIds) {
  const Walk walk = MakeWalk(TestCamera(), Orchard(), 30, [](int, int) { return true; });
  TrackerStats stats;
  const std::vector<Track> tracks = RunTracker(walk, {}, &stats);
  ASSERT_EQ(tracks.size(), Orchard().size());
  const std::map<int, std::vector<int64_t>> observed = ObservedFrames(walk);
  int total_observations = 0;
  for (const auto& [fruit, frames] : observed) total_observations += frames.size();
  std::set<int> fruits_seen;
  for (size_t k = 0; k < tracks.size(); ++k) {
    const Track& track = tracks[k];
    EXPECT_EQ(track.id, static_cast<int64_t>(k));
    const int fruit = FruitOf(track, walk);
    fruits_seen.insert(fruit);
    EXPECT_EQ(FrameSet(track), observed.at(fruit)) << "fruit " << fruit;
    EXPECT_GE(LongestConsecutiveRun(track), 10);
  }
  EXPECT_EQ(fruits_seen.size(), Orchard().size());
  // Ids follow first appearance: fruits enter the view left to right as the camera moves +x.
  for (size_t k = 1; k < tracks.size(); ++k) {
    EXPECT_LE(tracks[k - 1].first_frame(), tracks[k].first_frame());
  }
  EXPECT_EQ(stats.frames, 30);
  EXPECT_EQ(stats.tracks_started, 6);
  EXPECT_EQ(stats.observations, total_observations);
  EXPECT_EQ(stats.matches, total_observations - 6);
  ASSERT_EQ(stats.per_frame.size(), 30u);
  int matched = 0, started = 0;
  for (const FrameTrackingStats& f : stats.per_frame) {
    EXPECT_EQ(f.matched + f.started, f.observations);
    matched += f.matched;
    started += f.started;
  }
  EXPECT_EQ(matched, stats.matches);
  EXPECT_EQ(started, stats.tracks_started);
}

TEST(FrameTrackerTest, MissesSplitTracksUnlessTheTrackMayWait) {
  const Walk walk = MakeWalk(TestCamera(), Orchard(), 30,
                             [](int fruit, int frame) { return !Missed(fruit, frame); });
  const std::map<int, std::vector<int64_t>> observed = ObservedFrames(walk);
  int gaps = 0;
  for (const auto& [fruit, frames] : observed) gaps += ExpectedTracks(frames, 0) - 1;
  ASSERT_GE(gaps, 3) << "the miss pattern should split some tracks";

  for (int max_missed : {0, 1, 3}) {
    TrackerOptions options;
    options.max_missed_frames = max_missed;
    const std::vector<Track> tracks = RunTracker(walk, options);
    std::map<int, int> tracks_per_fruit;
    for (const Track& track : tracks) ++tracks_per_fruit[FruitOf(track, walk)];
    for (const auto& [fruit, frames] : observed) {
      EXPECT_EQ(tracks_per_fruit[fruit], ExpectedTracks(frames, max_missed))
          << "fruit " << fruit << " max_missed " << max_missed;
    }
  }
}

TEST(FrameTrackerTest, FalsePositivesMakeShortTracksThatTheCountRuleDrops) {
  Walk walk = MakeWalk(TestCamera(), Orchard(), 30, [](int, int) { return true; });
  const geometry::CameraModel camera = TestCamera();
  // A leaf blob without points, and one with points far behind the fruit, in one frame each.
  fusion::Observation leaf;
  leaf.frame = 12;
  leaf.box = cv::Rect(300, 400, 25, 20);
  leaf.mask = cv::Mat(leaf.box.size(), CV_8UC1, cv::Scalar(255));
  leaf.instance = static_cast<int>(walk.observations[12].size());
  walk.observations[12].push_back(leaf);
  walk.truth[12].push_back(100);
  const Sphere far_leaf{{0.8, 0.4, 2.5}, 0.03};
  fusion::Observation with_points = testing::Observe(camera, walk.views[20], far_leaf);
  ASSERT_GT(with_points.area_px, 0);
  with_points.instance = static_cast<int>(walk.observations[20].size());
  walk.observations[20].push_back(with_points);
  walk.truth[20].push_back(101);

  const std::vector<Track> tracks = RunTracker(walk, {});
  ASSERT_EQ(tracks.size(), Orchard().size() + 2);
  absl::StatusOr<CountSplit> split = ApplyCountRule(tracks);
  ASSERT_TRUE(split.ok());
  ASSERT_EQ(split->dropped.size(), 2u);
  for (const Track& dropped : split->dropped) {
    EXPECT_EQ(dropped.observations.size(), 1u);
    EXPECT_GE(FruitOf(dropped, walk), 100);
  }
  for (const Track& counted : split->counted) EXPECT_LT(FruitOf(counted, walk), 100);
}

TEST(FrameTrackerTest, WithoutPointsFallsBackToTheLastMask) {
  // Slow motion (about 4 px a frame): the unmoved last mask still overlaps the next one.
  Walk walk = MakeWalk(
      TestCamera(), Orchard(), 20, [](int, int) { return true; }, 0.2, 0.01);
  for (auto& frame : walk.observations) {
    for (fusion::Observation& o : frame) o.points_map.clear();
  }
  EXPECT_EQ(RunTracker(walk, {}).size(), Orchard().size());

  TrackerOptions no_fallback;
  no_fallback.fallback_to_mask_iou = false;
  int observations = 0;
  for (const auto& frame : walk.observations) observations += frame.size();
  EXPECT_EQ(RunTracker(walk, no_fallback).size(), static_cast<size_t>(observations));
}

TEST(FrameTrackerTest, FastMotionNeedsTheReprojectedPoints) {
  // 8 cm a frame at 1.2 m is about 33 px, more than a fruit's diameter: unmoved masks never
  // overlap, reprojected points do.
  Walk walk = MakeWalk(TestCamera(), Orchard(), 30, [](int, int) { return true; });
  EXPECT_EQ(RunTracker(walk, {}).size(), Orchard().size());
  int observations = 0;
  for (auto& frame : walk.observations) {
    for (fusion::Observation& o : frame) o.points_map.clear();
    observations += frame.size();
  }
  EXPECT_EQ(RunTracker(walk, {}).size(), static_cast<size_t>(observations));
}

TEST(FrameTrackerTest, ASparseFootprintFallsBackToTheMovedMask) {
  // One LiDAR point per mask (a small fruit): its footprint is a dot that overlaps no mask, so
  // every observation starts a track, unless the dot is replaced by the moved last mask.
  Walk walk = MakeWalk(TestCamera(), Orchard(), 30, [](int, int) { return true; });
  int observations = 0;
  for (auto& frame : walk.observations) {
    for (fusion::Observation& o : frame) {
      o.points_map.assign(1, o.centroid_map.cast<float>());
      ++observations;
    }
  }
  EXPECT_EQ(RunTracker(walk, {}).size(), static_cast<size_t>(observations));
  TrackerOptions moved;
  moved.min_footprint_coverage = 0.25;
  const std::vector<Track> tracks = RunTracker(walk, moved);
  EXPECT_LE(tracks.size(), Orchard().size() + 2);
  size_t long_tracks = 0;
  for (const Track& track : tracks) {
    FruitOf(track, walk);
    long_tracks += track.observations.size() > 1 ? 1 : 0;
  }
  // Slivers at the image border (a few px wide) may stay alone; every fruit gets one long track.
  EXPECT_EQ(long_tracks, Orchard().size());
  moved.min_footprint_coverage = 1.5;
  EXPECT_FALSE(moved.Validate().ok());
}

fusion::Observation Bar(int64_t frame, int x) {
  fusion::Observation o;
  o.frame = frame;
  o.box = cv::Rect(x, 100, 100, 10);
  o.mask = cv::Mat(o.box.size(), CV_8UC1, cv::Scalar(255));
  return o;
}

// Two 100x10 bars shifted by `shift` px: IoU = (100 - shift) / (100 + shift).
size_t TracksForShift(int shift) {
  FrameTracker tracker;
  const geometry::CameraModel camera = TestCamera();
  EXPECT_TRUE(tracker.Step(camera, testing::ViewAt(0), {Bar(0, 100)}).ok());
  EXPECT_TRUE(tracker.Step(camera, testing::ViewAt(1), {Bar(1, 100 + shift)}).ok());
  return tracker.Finish().size();
}

TEST(FrameTrackerTest, ACentroidGateKeepsATrackOffTheFruitBehindIt) {
  // Fruit A hides fruit B, 7 cm behind it on the same line of sight. In frame 1 the detector
  // misses A and sees B, whose disc covers A's footprint almost exactly.
  const geometry::CameraModel camera = TestCamera();
  const Sphere a{{0.0, 0.0, 1.20}, 0.035}, b{{0.0, 0.0, 1.27}, 0.035};
  const fusion::CameraView v0 = testing::ViewAt(0, 0.0, 0.02), v1 = testing::ViewAt(1, 0.0, 0.02);
  auto run = [&](const TrackerOptions& options, TrackerStats* stats) {
    FrameTracker tracker(options);
    EXPECT_TRUE(tracker.Step(camera, v0, {testing::Observe(camera, v0, a)}).ok());
    EXPECT_TRUE(tracker.Step(camera, v1, {testing::Observe(camera, v1, b)}).ok());
    *stats = tracker.stats();
    return tracker.Finish();
  };
  TrackerStats stats;
  EXPECT_EQ(run({}, &stats).size(), 1u);  // A's track took B's mask
  EXPECT_EQ(stats.pairs_beyond_centroid_distance, 0);
  TrackerOptions gated;
  gated.max_centroid_distance_m = 0.04;
  EXPECT_EQ(run(gated, &stats).size(), 2u);
  EXPECT_EQ(stats.pairs_beyond_centroid_distance, 1);
  // The same fruit seen again passes the gate.
  FrameTracker tracker(gated);
  ASSERT_TRUE(tracker.Step(camera, v0, {testing::Observe(camera, v0, a)}).ok());
  ASSERT_TRUE(tracker.Step(camera, v1, {testing::Observe(camera, v1, a)}).ok());
  EXPECT_EQ(tracker.Finish().size(), 1u);
  gated.max_centroid_distance_m = -0.1;
  EXPECT_FALSE(gated.Validate().ok());
}

TEST(FrameTrackerTest, ALateralGateKeepsATrackOffTheNeighbourBesideIt) {
  // Fruit B hangs one radius beside fruit A, at the same depth. In frame 1 the detector misses A
  // and sees B, whose disc overlaps A's footprint above the minimum IoU; B's mask centre lies
  // 4.5 cm across the line of sight from A.
  const geometry::CameraModel camera = TestCamera();
  const Sphere a{{0.0, 0.0, 1.20}, 0.045}, b{{0.045, 0.0, 1.20}, 0.045};
  const fusion::CameraView v0 = testing::ViewAt(0, 0.0, 0.02), v1 = testing::ViewAt(1, 0.0, 0.02);
  auto run = [&](const TrackerOptions& options, const Sphere& second, TrackerStats* stats) {
    FrameTracker tracker(options);
    EXPECT_TRUE(tracker.Step(camera, v0, {testing::Observe(camera, v0, a)}).ok());
    EXPECT_TRUE(tracker.Step(camera, v1, {testing::Observe(camera, v1, second)}).ok());
    *stats = tracker.stats();
    return tracker.Finish();
  };
  TrackerStats stats;
  EXPECT_EQ(run({}, b, &stats).size(), 1u);  // A's track took B's mask
  EXPECT_EQ(stats.pairs_beyond_lateral, 0);
  TrackerOptions gated;
  gated.max_lateral_m = 0.04;
  EXPECT_EQ(run(gated, b, &stats).size(), 2u);
  EXPECT_EQ(stats.pairs_beyond_lateral, 1);
  gated.max_lateral_m = 0.05;
  EXPECT_EQ(run(gated, b, &stats).size(), 1u);
  gated.max_lateral_m = 0.04;
  EXPECT_EQ(run(gated, a, &stats).size(), 1u);  // the same fruit seen again passes
  EXPECT_EQ(stats.pairs_beyond_lateral, 0);
  gated.max_lateral_m = -0.1;
  EXPECT_FALSE(gated.Validate().ok());
}

TEST(FrameTrackerTest, AugmentedColumnsLeaveAPairJustBelowTheMinimumIoUUnmatched) {
  EXPECT_EQ(TracksForShift(66), 1u);  // IoU 34/166 = 0.205 > 0.2
  EXPECT_EQ(TracksForShift(67), 2u);  // IoU 33/167 = 0.198 < 0.2
}

TEST(FrameTrackerTest, AssignmentIsGlobalNotGreedy) {
  // Bars of 100 px: A = [100, 200), B = [47, 147); new: P = [80, 180), Q = [133, 233).
  // IoU(A,P) = 0.67 is the best pair, but greedy (A-P, B unmatched: cost 0.33 + 0.8) loses to
  // A-Q, B-P (IoU 0.50 and 0.50: cost 0.99).
  FrameTracker tracker;
  const geometry::CameraModel camera = TestCamera();
  ASSERT_TRUE(tracker.Step(camera, testing::ViewAt(0), {Bar(0, 100), Bar(0, 47)}).ok());
  ASSERT_TRUE(tracker.Step(camera, testing::ViewAt(1), {Bar(1, 80), Bar(1, 133)}).ok());
  EXPECT_EQ(tracker.stats().matches, 2);
  const std::vector<Track> tracks = tracker.Finish();
  ASSERT_EQ(tracks.size(), 2u);
  ASSERT_EQ(tracks[0].observations.size(), 2u);
  EXPECT_EQ(tracks[0].observations[1].box.x, 133);
  ASSERT_EQ(tracks[1].observations.size(), 2u);
  EXPECT_EQ(tracks[1].observations[1].box.x, 80);
}

TEST(FrameTrackerTest, RejectsBadInput) {
  const geometry::CameraModel camera = TestCamera();
  FrameTracker tracker;
  ASSERT_TRUE(tracker.Step(camera, testing::ViewAt(3), {Bar(3, 10)}).ok());
  EXPECT_FALSE(tracker.Step(camera, testing::ViewAt(3), {}).ok());
  EXPECT_FALSE(tracker.Step(camera, testing::ViewAt(4), {Bar(5, 10)}).ok());
  fusion::Observation wrong_size = Bar(4, 10);
  wrong_size.box.width = 50;
  EXPECT_FALSE(tracker.Step(camera, testing::ViewAt(4), {wrong_size}).ok());
  EXPECT_FALSE(tracker.Step(geometry::CameraModel{}, testing::ViewAt(4), {}).ok());
  EXPECT_TRUE(tracker.Step(camera, testing::ViewAt(4), {}).ok());

  TrackerOptions bad;
  bad.min_iou = 0.0;
  EXPECT_FALSE(bad.Validate().ok());
  bad = {};
  bad.max_missed_frames = -1;
  EXPECT_FALSE(bad.Validate().ok());
  EXPECT_FALSE(FrameTracker(bad).Step(camera, testing::ViewAt(0), {}).ok());
}

TEST(FrameTrackerTest, FinishedTracksOwnBoxSizedMasks) {
  const geometry::CameraModel camera = TestCamera();
  cv::Mat image(camera.height, camera.width, CV_8UC1, cv::Scalar(0));
  fusion::Observation o;
  o.frame = 0;
  o.box = cv::Rect(50, 60, 20, 10);
  image(o.box).setTo(255);
  o.mask = image(o.box);
  ASSERT_TRUE(o.mask.isSubmatrix());
  FrameTracker tracker;
  ASSERT_TRUE(tracker.Step(camera, testing::ViewAt(0), {o}).ok());
  const std::vector<Track> tracks = tracker.Finish();
  ASSERT_EQ(tracks.size(), 1u);
  const cv::Mat& kept = tracks[0].observations[0].mask;
  EXPECT_FALSE(kept.isSubmatrix());
  EXPECT_EQ(kept.total(), 200u);
  EXPECT_EQ(tracks[0].observations[0].area_px, 200);
  EXPECT_TRUE(tracker.Finish().empty());
}

}  // namespace
}  // namespace orchard::tracking
