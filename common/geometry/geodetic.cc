#include "geometry/geodetic.h"

#include <cmath>

namespace orchard::geometry {
namespace {

constexpr double kA = 6378137.0;            // WGS84 semi-major axis
constexpr double kF = 1.0 / 298.257223563;  // flattening
constexpr double kE2 = kF * (2.0 - kF);     // first eccentricity squared
constexpr double kDeg = M_PI / 180.0;

double PrimeVerticalRadius(double sin_lat) { return kA / std::sqrt(1.0 - kE2 * sin_lat * sin_lat); }

}  // namespace

Eigen::Vector3d GeodeticToEcef(const Geodetic& g) {
  const double lat = g.lat_deg * kDeg, lon = g.lon_deg * kDeg;
  const double n = PrimeVerticalRadius(std::sin(lat));
  return {(n + g.alt_m) * std::cos(lat) * std::cos(lon),
          (n + g.alt_m) * std::cos(lat) * std::sin(lon),
          (n * (1.0 - kE2) + g.alt_m) * std::sin(lat)};
}

Geodetic EcefToGeodetic(const Eigen::Vector3d& ecef) {
  const double p = std::hypot(ecef.x(), ecef.y());
  const double lon = std::atan2(ecef.y(), ecef.x());
  double lat = std::atan2(ecef.z(), p * (1.0 - kE2));
  double alt = 0.0;
  for (int i = 0; i < 10; ++i) {
    const double s = std::sin(lat);
    const double n = PrimeVerticalRadius(s);
    alt = p > 1e-9 ? p / std::cos(lat) - n : std::abs(ecef.z()) - kA * std::sqrt(1.0 - kE2);
    const double next = std::atan2(ecef.z(), p * (1.0 - kE2 * n / (n + alt)));
    const bool done = std::abs(next - lat) < 1e-14;
    lat = next;
    if (done) break;
  }
  const double n = PrimeVerticalRadius(std::sin(lat));
  if (p > 1e-9) alt = p / std::cos(lat) - n;
  return {lat / kDeg, lon / kDeg, alt};
}

LocalTangentPlane::LocalTangentPlane(const Geodetic& origin)
    : origin_(origin), origin_ecef_(GeodeticToEcef(origin)) {
  const double lat = origin.lat_deg * kDeg, lon = origin.lon_deg * kDeg;
  const double sl = std::sin(lat), cl = std::cos(lat), so = std::sin(lon), co = std::cos(lon);
  enu_from_ecef_ << -so, co, 0.0,  //
      -sl * co, -sl * so, cl,      //
      cl * co, cl * so, sl;
}

Eigen::Vector3d LocalTangentPlane::ToEnu(const Geodetic& g) const {
  return enu_from_ecef_ * (GeodeticToEcef(g) - origin_ecef_);
}

Geodetic LocalTangentPlane::ToGeodetic(const Eigen::Vector3d& enu) const {
  return EcefToGeodetic(origin_ecef_ + enu_from_ecef_.transpose() * enu);
}

}  // namespace orchard::geometry
