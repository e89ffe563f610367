#include "tracking/visibility_rule.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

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

// The reference: every pixel centre within the radius, counted one by one.
double BruteForceShare(const Eigen::Vector2d& c, double r, int width, int height) {
  int64_t all = 0, inside = 0;
  for (int y = static_cast<int>(std::floor(c.y() - r)) - 1; y <= c.y() + r + 1; ++y) {
    for (int x = static_cast<int>(std::floor(c.x() - r)) - 1; x <= c.x() + r + 1; ++x) {
      if ((x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y()) > r * r) continue;
      ++all;
      if (x >= 0 && y >= 0 && x < width && y < height) ++inside;
    }
  }
  return all == 0 ? -1.0 : static_cast<double>(inside) / static_cast<double>(all);
}

TEST(VisibilityRuleTest, DiscShareInImageCountsThePixelsInside) {
  EXPECT_DOUBLE_EQ(DiscShareInImage({100.0, 50.0}, 14.0, 200, 100), 1.0);
  EXPECT_DOUBLE_EQ(DiscShareInImage({-0.5, 50.0}, 14.0, 200, 100), 0.5);
  EXPECT_DOUBLE_EQ(DiscShareInImage({199.5, 50.0}, 14.0, 200, 100), 0.5);
  EXPECT_DOUBLE_EQ(DiscShareInImage({-0.5, -0.5}, 14.0, 200, 100), 0.25);
  EXPECT_DOUBLE_EQ(DiscShareInImage({-30.0, 50.0}, 14.0, 200, 100), 0.0);
  EXPECT_DOUBLE_EQ(DiscShareInImage({10.3, 20.7}, 0.2, 200, 100), 1.0);
  EXPECT_DOUBLE_EQ(DiscShareInImage({-3.0, 20.7}, 0.2, 200, 100), 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-20.0, 220.0), v(-20.0, 120.0), r(0.75, 30.0);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d c(u(rng), v(rng));
    const double radius = r(rng);
    EXPECT_DOUBLE_EQ(DiscShareInImage(c, radius, 200, 100), BruteForceShare(c, radius, 200, 100))
        << c.transpose() << " r " << radius;
  }
}

TEST(VisibilityRuleTest, AFruitCutByTheImageEdgeIsNotASliverWithTheImage) {
  // The 7 cm fruit at 1.75 m (radius 14 px) centred on the image's left edge: half of it lies in
  // the image, and its masks show 0.35 of that half.
  geometry::CameraModel camera;
  camera.width = 200;
  camera.height = 100;
  camera.fx = camera.fy = 700.0;
  camera.cx = 100.0;
  camera.cy = 50.0;
  const std::vector<fusion::CameraView> views = {{0, 0.0}, {1, 0.1}, {2, 0.2}, {3, 0.3}};
  const Eigen::Vector3d centre((-0.5 - camera.cx) / camera.fx * 1.75, 0.0, 1.75);
  const double half_disc = 0.5 * M_PI * 14.0 * 14.0;
  Track track;
  for (int64_t frame = 0; frame < 4; ++frame) {
    track.observations.push_back(ObservationOf(static_cast<int>(0.35 * half_disc), 1.75));
    track.observations.back().frame = frame;
  }
  const DiscImage image{&camera, &views, centre};
  EXPECT_EQ(WellSeenObservations(track, 0.07, camera.fx, 0.3), 0);
  EXPECT_EQ(WellSeenObservations(track, 0.07, camera.fx, 0.3, 0, &image), 4);
  // A frame without a view draws the whole disc.
  track.observations.back().frame = 9;
  EXPECT_EQ(WellSeenObservations(track, 0.07, camera.fx, 0.3, 0, &image), 3);
  // Inside the image the disc is whole either way.
  const DiscImage middle{&camera, &views, Eigen::Vector3d(0.0, 0.0, 1.75)};
  EXPECT_EQ(WellSeenObservations(track, 0.07, camera.fx, 0.3, 0, &middle), 0);
}

}  // namespace
}  // namespace orchard::tracking
