#include "ouster_beams.h"

#include <cmath>

namespace orchard::sim {
namespace {

// Beam angles of the real OS-0-128 (firmware v2.5.2) from
// shared/data/orchard-rig/ouster_os0_128_2048x10_metadata.json.
constexpr double kAltitudeDeg[128] = {
    46.15,  45.08,  44.29,  43.78,  43.14,  42.07,  41.29,  40.78,  40.15,  39.10,  38.31,  37.81,
    37.17,  36.13,  35.35,  34.83,  34.21,  33.19,  32.42,  31.89,  31.25,  30.26,  29.50,  28.96,
    28.33,  27.34,  26.61,  26.05,  25.41,  24.45,  23.71,  23.13,  22.51,  21.57,  20.84,  20.25,
    19.63,  18.72,  17.98,  17.39,  16.75,  15.88,  15.14,  14.52,  13.90,  13.06,  12.31,  11.68,
    11.06,  10.26,  9.51,   8.85,   8.22,   7.43,   6.69,   6.03,   5.41,   4.64,   3.92,   3.22,
    2.58,   1.83,   1.11,   0.40,   -0.23,  -0.96,  -1.68,  -2.42,  -3.04,  -3.73,  -4.48,  -5.23,
    -5.87,  -6.54,  -7.27,  -8.05,  -8.69,  -9.35,  -10.06, -10.88, -11.51, -12.15, -12.88, -13.71,
    -14.35, -14.97, -15.70, -16.54, -17.20, -17.80, -18.52, -19.39, -20.05, -20.64, -21.37, -22.25,
    -22.92, -23.48, -24.20, -25.10, -25.78, -26.34, -27.06, -27.97, -28.68, -29.22, -29.94, -30.88,
    -31.59, -32.09, -32.84, -33.80, -34.50, -35.00, -35.74, -36.73, -37.47, -37.95, -38.70, -39.69,
    -40.43, -40.91, -41.64, -42.69, -43.45, -43.94, -44.68, -45.71};
constexpr double kAzimuthDeg[128] = {
    10.76, 3.38,  -3.82, -10.88, 10.37, 3.28,  -3.68,  -10.47, 10.04, 3.20,  -3.54, -10.13, 9.74,
    3.11,  -3.43, -9.84, 9.53,   3.03,  -3.32, -9.58,  9.28,   2.98,  -3.22, -9.36, 9.10,   2.93,
    -3.15, -9.15, 8.94,  2.86,   -3.09, -8.98, 8.80,   2.85,   -3.05, -8.85, 8.71,  2.84,   -2.98,
    -8.74, 8.59,  2.78,  -2.95,  -8.61, 8.50,  2.78,   -2.90,  -8.54, 8.47,  2.76,  -2.87,  -8.47,
    8.41,  2.77,  -2.84, -8.42,  8.41,  2.76,  -2.82,  -8.38,  8.39,  2.78,  -2.81, -8.35,  8.40,
    2.77,  -2.79, -8.36, 8.42,   2.78,  -2.80, -8.38,  8.45,   2.81,  -2.78, -8.39, 8.49,   2.85,
    -2.79, -8.43, 8.56,  2.87,   -2.81, -8.49, 8.65,   2.91,   -2.80, -8.57, 8.74,  2.95,   -2.84,
    -8.64, 8.86,  3.01,  -2.86,  -8.75, 9.00,  3.07,   -2.88,  -8.87, 9.16,  3.13,  -2.92,  -9.02,
    9.34,  3.21,  -2.96, -9.21,  9.55,  3.29,  -3.04,  -9.42,  9.79,  3.37,  -3.10, -9.67,  10.10,
    3.49,  -3.17, -9.96, 10.41,  3.62,  -3.29, -10.32, 10.79,  3.79,  -3.40, -10.72};

}  // namespace

OusterBeams MakeOusterBeams(int columns) {
  OusterBeams beams;
  beams.rows = 128;
  beams.columns = columns;
  beams.direction.resize(static_cast<size_t>(beams.rows) * columns);
  beams.offset.resize(beams.direction.size());
  // Ouster SDK make_xyz_lut: encoder angle per column, beam azimuth and altitude per row,
  // beam origin offset, then lidar_to_sensor_transform (x, y flipped; z + 36.18 mm).
  constexpr double kBeamOriginMm = 27.67;
  constexpr double kLidarToSensorZ = 0.03618;
  for (int u = 0; u < beams.rows; ++u) {
    const double azimuth = -kAzimuthDeg[u] * M_PI / 180.0;
    const double altitude = kAltitudeDeg[u] * M_PI / 180.0;
    for (int v = 0; v < columns; ++v) {
      const double encoder = 2.0 * M_PI - v * 2.0 * M_PI / columns;
      const Eigen::Vector3d dir(std::cos(encoder + azimuth) * std::cos(altitude),
                                std::sin(encoder + azimuth) * std::cos(altitude),
                                std::sin(altitude));
      const Eigen::Vector3d off =
          (Eigen::Vector3d(std::cos(encoder), std::sin(encoder), 0.0) - dir) * kBeamOriginMm * 1e-3;
      const size_t i = static_cast<size_t>(u) * columns + v;
      beams.direction[i] = Eigen::Vector3d(-dir.x(), -dir.y(), dir.z());
      beams.offset[i] = Eigen::Vector3d(-off.x(), -off.y(), off.z() + kLidarToSensorZ);
    }
  }
  return beams;
}

double BeamAltitudeDeg(int row) { return kAltitudeDeg[row]; }
double BeamAzimuthDeg(int row) { return kAzimuthDeg[row]; }

}  // namespace orchard::sim
