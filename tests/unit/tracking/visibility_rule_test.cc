#include "tracking/visibility_rule.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace orchard::tracking
