#include "tracking/visibility_rule.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace orchard::tracking {
namespace {

fusion::Observation ObservationOf(int area_px, double depth_m) {
  fusion::Observation o;
  o.area_px = area_px;
  o.depth_m = depth_m;
  return o;
}

TEST(VisibilityRuleTest, CountsObservationsShowingEnoughOfTheFruit) {
  // A 7 cm fruit at 1.75 m with fx = 700 px: a disc of radius 14 px, ~616 px.
  const double fx = 700.0, diameter = 0.07;
  const double disc = M_PI * 14.0 * 14.0;
  Track track;
  track.observations = {ObservationOf(static_cast<int>(0.9 * disc), 1.75),
                        ObservationOf(static_cast<int>(0.35 * disc), 1.75),
                        ObservationOf(static_cast<int>(0.25 * disc), 1.75),
                        ObservationOf(static_cast<int>(0.9 * disc), 0.0),  // no depth
                        // Twice as far: a quarter of the disc area suffices for the same share.
                        ObservationOf(static_cast<int>(0.32 * disc / 4.0), 3.5)};
  EXPECT_EQ(WellSeenObservations(track, diameter, fx, 0.3), 3);
  EXPECT_EQ(WellSeenObservations(track, diameter, fx, 0.0), 4);
  EXPECT_EQ(WellSeenObservations(track, diameter, fx, 0.5), 1);
  EXPECT_EQ(WellSeenObservations(Track{}, diameter, fx, 0.3), 0);
}

TEST(VisibilityRuleTest, AGapBetweenWellSeenObservationsCountsWhenFilled) {
  const double fx = 700.0, diameter = 0.07;
  const double disc = M_PI * 14.0 * 14.0;
  auto at = [&](int64_t frame, double share) {
    fusion::Observation o = ObservationOf(static_cast<int>(share * disc), 1.75);
    o.frame = frame;
    return o;
  };
  Track track;
  // Well seen in 1, 3 and 4 (the detector missed 2), a sliver in 5, well seen in 7 and 10.
  track.observations = {at(1, 0.9), at(3, 0.8), at(4, 0.7), at(5, 0.1), at(7, 0.9), at(10, 0.9)};
  EXPECT_EQ(WellSeenObservations(track, diameter, fx, 0.3), 5);
  EXPECT_EQ(WellSeenObservations(track, diameter, fx, 0.3, 1), 6);
  // Gap 4 -> 7 has the sliver in it; 7 -> 10 is a gap of two.
  EXPECT_EQ(WellSeenObservations(track, diameter, fx, 0.3, 2), 8);
  EXPECT_EQ(WellSeenObservations(Track{}, diameter, fx, 0.3, 1), 0);
}

TEST(VisibilityRuleTest, AFloorOnTheDiameterTurnsSliversOfAnUndersizedFruitBack) {
  // A 7 cm fruit seen only in part, sized 4 cm from that part: its masks of 0.2 of the true disc
  // look like 0.6 of the small one. With the session's median (7.2 cm) x 0.9 as a floor they
  // are slivers again.
  const double fx = 700.0;
  const double disc = M_PI * 14.0 * 14.0;  // 7 cm at 1.75 m
  Track track;
  for (int i = 0; i < 5; ++i)
    track.observations.push_back(ObservationOf(static_cast<int>(0.2 * disc), 1.75));
  EXPECT_EQ(WellSeenObservations(track, 0.04, fx, 0.3), 5);
  const double floor = DiameterFloor({0.070, 0.040, 0.075, 0.072, 0.068, 0.080, 0.073}, 0.9);
  EXPECT_NEAR(floor, 0.9 * 0.072, 1e-12);
  EXPECT_EQ(WellSeenObservations(track, std::max(0.04, floor), fx, 0.3), 0);
  EXPECT_EQ(DiameterFloor({}, 0.9), 0.0);
  EXPECT_EQ(DiameterFloor({0.05, 0.06}, 1.0), 0.06);
}

}  // namespace
}  // namespace orchard::tracking
