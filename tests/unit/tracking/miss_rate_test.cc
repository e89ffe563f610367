#include "tracking/miss_rate.h"

#include <gtest/gtest.h>

#include <random>

namespace orchard::tracking {
namespace {

// Tracks of fruit in view for `visible` frames each, each frame detected with 1 - miss.
std::vector<Track> TracksWithMisses(double miss, int fruits, int visible, unsigned seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution missed(miss);
  std::vector<Track> tracks;
  for (int i = 0; i < fruits; ++i) {
    Track track;
    track.id = i;
    for (int f = 0; f < visible; ++f) {
      if (missed(rng)) continue;
      fusion::Observation o;
      o.frame = 1000 * i + f;
      track.observations.push_back(o);
    }
    tracks.push_back(std::move(track));
  }
  return tracks;
}

class MissRateTest : public ::testing::TestWithParam<double> {};

TEST_P(MissRateTest, RecoversTheDetectorsMissRateFromOneFrameGaps) {
  const double miss = GetParam();
  const GapCounts gaps = CountGaps(TracksWithMisses(miss, 200, 200, 7), 6);
  EXPECT_EQ(gaps.tracks, 200);
  EXPECT_NEAR(gaps.MissRate(), miss, 0.015);
  EXPECT_NEAR(gaps.OneMissedShare(), miss / (1.0 + miss), 0.01);
}

INSTANTIATE_TEST_SUITE_P(Rates, MissRateTest, ::testing::Values(0.0, 0.1, 0.25, 0.4));

TEST(MissRate, ReadsLowInShortViews) {
  // A fruit in view for 15 frames: a two-frame step cannot start at its second-last frame.
  const double rate = CountGaps(TracksWithMisses(0.25, 2000, 15, 7), 6).MissRate();
  EXPECT_LT(rate, 0.24);
  EXPECT_GT(rate, 0.21);
}

TEST(MissRate, ShortTracksAndLongGapsDoNotCount) {
  Track short_track;  // three observations with one-frame gaps: below min_observations
  for (int f : {0, 2, 4}) {
    fusion::Observation o;
    o.frame = f;
    short_track.observations.push_back(o);
  }
  Track long_track;  // frames 10-15, then a 5-frame gap (another pass), 21-26
  for (int f = 10; f <= 26; ++f) {
    if (f > 15 && f < 21) continue;
    fusion::Observation o;
    o.frame = f;
    long_track.observations.push_back(o);
  }
  const GapCounts gaps = CountGaps({short_track, long_track}, 4);
  EXPECT_EQ(gaps.tracks, 1);
  EXPECT_EQ(gaps.next_frame, 10);
  EXPECT_EQ(gaps.one_missed, 0);
  EXPECT_DOUBLE_EQ(gaps.MissRate(), 0.0);
  EXPECT_DOUBLE_EQ(CountGaps({}, 4).MissRate(), 0.0);
  EXPECT_EQ(CountGaps({short_track}, 3).one_missed, 2);
  EXPECT_DOUBLE_EQ(CountGaps({short_track}, 3).MissRate(), 1.0);
}

}  // namespace
}  // namespace orchard::tracking
