#include "tracking/count_rule.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

namespace orchard::tracking {
namespace {

Track TrackWithFrames(int64_t id, const std::vector<int64_t>& frames) {
  Track track;
  track.id = id;
  for (int64_t f : frames) {
    fusion::Observation o;
    o.frame = f;
    track.observations.push_back(o);
  }
  return track;
}

// A track whose observations' LiDAR centroids all lie at `at`.
Track TrackAt(int64_t id, const std::vector<int64_t>& frames, const Eigen::Vector3d& at) {
  Track track = TrackWithFrames(id, frames);
  for (fusion::Observation& o : track.observations) {
    o.points_map = {at.cast<float>()};
    o.centroid_map = at;
  }
  return track;
}

TEST(TrackTest, FrameSetAndLongestRun) {
  const Track track = TrackWithFrames(1, {2, 3, 4, 7, 8, 9, 10, 12});
  EXPECT_EQ(FrameSet(track), (std::vector<int64_t>{2, 3, 4, 7, 8, 9, 10, 12}));
  EXPECT_EQ(LongestConsecutiveRun(track), 4);
  EXPECT_EQ(LongestConsecutiveRun(Track{}), 0);
  EXPECT_EQ(LongestConsecutiveRun(TrackWithFrames(2, {5})), 1);
  EXPECT_TRUE(DisjointFrames({1, 3, 5}, {2, 4, 6}));
  EXPECT_FALSE(DisjointFrames({1, 3, 5}, {0, 5}));
  EXPECT_TRUE(DisjointFrames({}, {1}));
}

TEST(CountRuleTest, MoreThanThreeConsecutiveFrames) {
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 3})));
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {1, 2, 3, 4})));
  // Five frames but at most three in a row.
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 4, 5, 6})));
  CountRuleOptions options;
  options.min_consecutive_frames = 1;
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {4, 5}), options));
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {4, 6, 8}), options));
}

TEST(CountRuleTest, GapsWithinTheTrackersReach) {
  const Track gappy = TrackWithFrames(0, {1, 2, 4, 5, 7, 10, 11});
  EXPECT_EQ(LongestConsecutiveRun(gappy), 2);
  EXPECT_EQ(LongestConsecutiveRun(gappy, 1), 5);  // 1 2 _ 4 5 _ 7, then a gap of two
  EXPECT_EQ(LongestConsecutiveRun(gappy, 2), 7);
  CountRuleOptions options;
  EXPECT_FALSE(PassesCountRule(gappy, options));
  options.max_gap_frames = 1;
  EXPECT_TRUE(PassesCountRule(gappy, options));
  options.max_gap_frames = -1;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(CountRuleTest, ScalesWithTheFrameRate) {
  CountRuleOptions options;
  options.reference_rate_hz = 5.0;
  EXPECT_EQ(RequiredRun(options, 0.0), 3);  // unknown rate
  EXPECT_EQ(RequiredRun(options, 5.0), 3);
  EXPECT_EQ(RequiredRun(options, 4.0), 3);   // never below the rule
  EXPECT_EQ(RequiredRun(options, 10.0), 7);  // seen in 8 frames: the same 0.8 s
  EXPECT_EQ(RequiredRun(options, 20.0), 15);
  const Track five = TrackWithFrames(0, {1, 2, 3, 4, 5});
  EXPECT_TRUE(PassesCountRule(five, options, 5.0));
  EXPECT_FALSE(PassesCountRule(five, options, 10.0));
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 3, 4, 5, 6, 7}), options, 10.0));
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {1, 2, 3, 4, 5, 6, 7, 8}), options, 10.0));
  options.min_consecutive_frames = 2;
  EXPECT_EQ(RequiredRun(options, 10.0), 5);
  options.reference_rate_hz = 0.0;
  EXPECT_EQ(RequiredRun(options, 10.0), 2);  // unscaled
  options.reference_rate_hz = -1.0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(CountRuleTest, ASlowWalkRaisesTheRateTheRuleSees) {
  CountRuleOptions options;
  options.min_consecutive_frames = 2;
  options.reference_rate_hz = 5.0;
  EXPECT_DOUBLE_EQ(CountRate(options, 5.0, 0.75), 5.0);  // off
  options.reference_speed_mps = 1.0;
  EXPECT_DOUBLE_EQ(CountRate(options, 5.0, 0.0), 5.0);  // unknown speed
  EXPECT_DOUBLE_EQ(CountRate(options, 5.0, 1.2), 5.0);  // never below the camera's rate
  EXPECT_DOUBLE_EQ(CountRate(options, 5.0, 1.0), 5.0);
  EXPECT_DOUBLE_EQ(CountRate(options, 5.0, 0.5), 10.0);
  // Standing still for most of the session: at most kMaxWalkScale.
  EXPECT_DOUBLE_EQ(CountRate(options, 5.0, 0.01), 5.0 * kMaxWalkScale);
  // At 0.75 m/s a 5 Hz camera gives a track the frames of 6.7 Hz at 1 m/s: seen in 4, not 3.
  const double rate = CountRate(options, 5.0, 0.75);
  EXPECT_EQ(RequiredRun(options, rate), 3);
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 3}), options, rate));
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {1, 2, 3, 4}), options, rate));
  // The larger of the camera's rate and the walk's.
  EXPECT_DOUBLE_EQ(CountRate(options, 10.0, 0.75), 10.0);
  EXPECT_DOUBLE_EQ(CountRate(options, 6.0, 0.5), 10.0);
  EXPECT_DOUBLE_EQ(CountRate(options, 10.0, 0.25), 10.0);
  options.reference_speed_mps = -1.0;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(CountRuleTest, TotalFramesCountRunsOfAnyLength) {
  // Two frames from each side of a row, joined: no run of three, four frames in all.
  const Track joined = TrackWithFrames(0, {10, 11, 150, 151});
  CountRuleOptions options;
  options.min_consecutive_frames = 2;
  EXPECT_FALSE(PassesCountRule(joined, options));
  options.min_total_frames = 3;
  EXPECT_TRUE(PassesCountRule(joined, options));
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {10, 11, 150}), options));
  // A long enough run still counts on its own.
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {4, 5, 6}), options));
  // Scaled with the rate as the run: at 10 Hz more than 7 frames in all.
  options.reference_rate_hz = 5.0;
  EXPECT_EQ(RequiredTotal(options, 10.0), 7);
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 3, 4, 50, 51, 52}), options, 10.0));
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {1, 2, 3, 4, 50, 51, 52, 53}), options, 10.0));
  options.min_total_frames = -1;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(TrackTest, MissedFramesAndFilledRuns) {
  // 1 2 _ 4 5 _ _ 8, then a gap of three.
  const Track track = TrackWithFrames(1, {1, 2, 4, 5, 8, 12});
  EXPECT_EQ(MissedFrames(track, 0), 0);
  EXPECT_EQ(MissedFrames(track, 1), 1);
  EXPECT_EQ(MissedFrames(track, 2), 3);
  EXPECT_EQ(MissedFrames(track, 3), 6);
  EXPECT_EQ(LongestFilledRun(track, 0), 2);
  EXPECT_EQ(LongestFilledRun(track, 1), 5);
  EXPECT_EQ(LongestFilledRun(track, 2), 8);
  EXPECT_EQ(LongestFilledRun(track, 3), 12);
  EXPECT_EQ(MissedFrames(Track{}, 1), 0);
  EXPECT_EQ(LongestFilledRun(Track{}, 1), 0);
  EXPECT_EQ(LongestFilledRun(TrackWithFrames(2, {7}), 1), 1);
}

TEST(CountRuleTest, FilledGapsCountAsSeen) {
  // A fruit in view for four frames whose second the detector missed.
  const Track missed_once = TrackWithFrames(0, {1, 3, 4});
  CountRuleOptions options;
  options.min_consecutive_frames = 3;
  EXPECT_FALSE(PassesCountRule(missed_once, options));
  options.filled_gap_frames = 1;
  EXPECT_TRUE(PassesCountRule(missed_once, options));
  // max_gap_frames bridges the gap but counts only the frames seen.
  options.filled_gap_frames = 0;
  options.max_gap_frames = 1;
  EXPECT_FALSE(PassesCountRule(missed_once, options));
  // Three frames in a row stay three: nothing to fill.
  options.max_gap_frames = 0;
  options.filled_gap_frames = 1;
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 3}), options));
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {1, 2, 5}), options));  // a gap of two
  // In the total too: two frames from each side of a row, one of them missed.
  options.min_consecutive_frames = 2;
  options.min_total_frames = 3;
  EXPECT_TRUE(PassesCountRule(TrackWithFrames(0, {10, 12, 150}), options));
  options.filled_gap_frames = 0;
  EXPECT_FALSE(PassesCountRule(TrackWithFrames(0, {10, 12, 150}), options));
  options.filled_gap_frames = -1;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(CountRuleTest, SplitKeepsOrderAndReports) {
  std::vector<Track> tracks = {TrackWithFrames(10, {0, 1, 2, 3, 4}), TrackWithFrames(11, {3}),
                               TrackWithFrames(12, {5, 6, 7, 8}), TrackWithFrames(13, {1, 2})};
  const absl::StatusOr<CountSplit> split = ApplyCountRule(std::move(tracks));
  ASSERT_TRUE(split.ok());
  ASSERT_EQ(split->counted.size(), 2u);
  EXPECT_EQ(split->counted[0].id, 10);
  EXPECT_EQ(split->counted[1].id, 12);
  ASSERT_EQ(split->dropped.size(), 2u);
  EXPECT_EQ(split->dropped[0].id, 11);
  EXPECT_EQ(split->report.tracks_in, 4);
  EXPECT_EQ(split->report.counted, 2);
  EXPECT_EQ(split->report.dropped, 2);
  CountRuleOptions bad;
  bad.min_consecutive_frames = -1;
  EXPECT_FALSE(ApplyCountRule({}, bad).ok());
}

TEST(CountRuleTest, IsolatedTracksSeenOftenCountWhereNoCountedTrackIs) {
  CountRuleOptions options;
  options.min_consecutive_frames = 2;
  options.reference_rate_hz = 5.0;
  options.isolated_min_total_frames = 3;
  options.isolated_min_distance_m = 0.06;
  EXPECT_EQ(RequiredIsolatedTotal(options, 10.0), 7);
  EXPECT_EQ(RequiredIsolatedTotal(options, 5.0), 3);
  const std::vector<int64_t> eight_in_runs_of_four = {1, 2, 3, 4, 6, 7, 8, 9};
  std::vector<Track> tracks;
  tracks.push_back(TrackAt(1, {20, 21, 22, 23, 24, 25, 26}, {0, 0, 0}));  // counted: a run of 7
  tracks.push_back(TrackAt(2, eight_in_runs_of_four, {0.04, 0, 0}));      // beside track 1
  tracks.push_back(TrackAt(3, eight_in_runs_of_four, {0.50, 0, 0}));      // alone: counted
  tracks.push_back(TrackAt(4, {1, 2, 3, 4, 6, 7, 8}, {1.00, 0, 0}));      // alone, 7 frames
  // Two pieces of one fruit, both alone: the one seen more counts, and keeps the other away.
  tracks.push_back(TrackAt(5, eight_in_runs_of_four, {2.00, 0, 0}));
  tracks.push_back(TrackAt(6, {1, 2, 3, 4, 6, 7, 8, 9, 11}, {2.03, 0, 0}));
  tracks.push_back(TrackWithFrames(7, eight_in_runs_of_four));  // no points: no position
  absl::StatusOr<CountSplit> split = ApplyCountRule(tracks, options, 10.0);
  ASSERT_TRUE(split.ok());
  std::vector<int64_t> counted;
  for (const Track& t : split->counted) counted.push_back(t.id);
  EXPECT_EQ(counted, (std::vector<int64_t>{1, 3, 6}));
  EXPECT_EQ(split->report.isolated, 2);
  EXPECT_EQ(split->report.counted, 3);
  EXPECT_EQ(split->report.dropped, 4);
  // Off by either option.
  options.isolated_min_distance_m = 0.0;
  split = ApplyCountRule(tracks, options, 10.0);
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(split->report.isolated, 0);
  options.isolated_min_distance_m = 0.06;
  options.isolated_min_total_frames = 0;
  split = ApplyCountRule(tracks, options, 10.0);
  ASSERT_TRUE(split.ok());
  EXPECT_EQ(split->report.isolated, 0);
  options.isolated_min_total_frames = -1;
  EXPECT_FALSE(options.Validate().ok());
  options.isolated_min_total_frames = 3;
  options.isolated_min_distance_m = -0.01;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace orchard::tracking
