#include "geometry/geodetic.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace orchard::geometry {
namespace {

constexpr double kA = 6378137.0;
constexpr double kE2 = 6.69437999014e-3;

// Reference: Oslo, WGS84 (P. H. Aarnes, geodetics test suite).
TEST(GeodeticTest, MatchesAPublishedEcefReference) {
  const Geodetic oslo{59.907072474276958, 10.754482924017791, 63.8281};
  const Eigen::Vector3d ecef = GeodeticToEcef(oslo);
  EXPECT_NEAR(ecef.x(), 3149785.9652, 1e-3);
  EXPECT_NEAR(ecef.y(), 598260.8822, 1e-3);
  EXPECT_NEAR(ecef.z(), 5495348.4927, 1e-3);
  const Geodetic back = EcefToGeodetic(Eigen::Vector3d(3149785.9652, 598260.8822, 5495348.4927));
  EXPECT_NEAR(back.lat_deg, oslo.lat_deg, 1e-9);
  EXPECT_NEAR(back.lon_deg, oslo.lon_deg, 1e-9);
  EXPECT_NEAR(back.alt_m, oslo.alt_m, 1e-3);
}

TEST(GeodeticTest, AxesAndPoles) {
  EXPECT_NEAR((GeodeticToEcef({0, 0, 0}) - Eigen::Vector3d(kA, 0, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR((GeodeticToEcef({0, 90, 10}) - Eigen::Vector3d(0, kA + 10, 0)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(GeodeticToEcef({90, 0, 0}).z(), 6356752.314245, 1e-5);  // semi-minor axis
}

TEST(GeodeticTest, RoundTripsAnywhereNearTheSurface) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lat(-89.0, 89.0), lon(-180.0, 180.0), alt(-100, 9000);
  for (int i = 0; i < 200; ++i) {
    const Geodetic g{lat(rng), lon(rng), alt(rng)};
    const Geodetic back = EcefToGeodetic(GeodeticToEcef(g));
    EXPECT_NEAR(back.lat_deg, g.lat_deg, 1e-10);
    EXPECT_NEAR(back.lon_deg, g.lon_deg, 1e-10);
    EXPECT_NEAR(back.alt_m, g.alt_m, 1e-5);
  }
}

// Small steps follow the ellipsoid's radii of curvature: meridional M north, N cos(lat) east.
TEST(GeodeticTest, TangentPlaneStepsFollowTheRadiiOfCurvature) {
  const Geodetic origin{40.157, -76.307, 110.0};
  const LocalTangentPlane plane(origin);
  const double lat = origin.lat_deg * M_PI / 180.0;
  const double w = std::sqrt(1.0 - kE2 * std::sin(lat) * std::sin(lat));
  const double m = kA * (1.0 - kE2) / (w * w * w) + origin.alt_m;
  const double n = kA / w + origin.alt_m;
  const double d = 1e-4;  // degrees: ~11 m
  const Eigen::Vector3d north = plane.ToEnu({origin.lat_deg + d, origin.lon_deg, origin.alt_m});
  const Eigen::Vector3d east = plane.ToEnu({origin.lat_deg, origin.lon_deg + d, origin.alt_m});
  const Eigen::Vector3d up = plane.ToEnu({origin.lat_deg, origin.lon_deg, origin.alt_m + 5.0});
  EXPECT_NEAR(north.y(), m * d * M_PI / 180.0, 1e-3);
  EXPECT_NEAR(north.x(), 0.0, 1e-6);
  EXPECT_NEAR(east.x(), n * std::cos(lat) * d * M_PI / 180.0, 1e-3);
  EXPECT_NEAR(east.y(), 0.0, 1e-4);  // the parallel curves away from the east axis: ~x^2/2R
  EXPECT_NEAR((up - Eigen::Vector3d(0, 0, 5)).norm(), 0.0, 1e-6);
  EXPECT_NEAR(plane.ToEnu(origin).norm(), 0.0, 1e-6);
}

TEST(GeodeticTest, TangentPlaneRoundTrips) {
  const LocalTangentPlane plane({-33.9, 18.4, 30.0});
  for (const Eigen::Vector3d& enu :
       {Eigen::Vector3d(120.5, -40.25, 3.0), Eigen::Vector3d(-2e3, 5e3, -10)}) {
    EXPECT_NEAR((plane.ToEnu(plane.ToGeodetic(enu)) - enu).norm(), 0.0, 1e-6);
  }
}

}  // namespace
}  // namespace orchard::geometry
