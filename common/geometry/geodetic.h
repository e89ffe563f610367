#pragma once
// WGS84 geodetic coordinates and a local east-north-up (ENU) tangent plane.

#include <Eigen/Core>

namespace orchard::geometry {

struct Geodetic {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double alt_m = 0.0;  // above the ellipsoid
};

// Earth-centred, earth-fixed (ECEF) metres.
Eigen::Vector3d GeodeticToEcef(const Geodetic& g);
// Iterative (converges to < 1e-12 rad in a few steps for points near the surface).
Geodetic EcefToGeodetic(const Eigen::Vector3d& ecef);

// East-north-up metres about an origin: x east, y north, z up.
class LocalTangentPlane {
 public:
  explicit LocalTangentPlane(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  Eigen::Vector3d ToEnu(const Geodetic& g) const;
  Geodetic ToGeodetic(const Eigen::Vector3d& enu) const;

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d enu_from_ecef_;
};

}  // namespace orchard::geometry
