#pragma once

#include <Eigen/Core>
#include <vector>

namespace orchard::sim {

// Per-pixel ray of an OS-0-128 in the os_sensor frame: point = offset + range * direction.
// Index row * columns + column; column 0 is measured first in a scan.
struct OusterBeams {
  int rows = 0;
  int columns = 0;
  std::vector<Eigen::Vector3d> direction;
  std::vector<Eigen::Vector3d> offset;
};

OusterBeams MakeOusterBeams(int columns);
double BeamAltitudeDeg(int row);
double BeamAzimuthDeg(int row);

}  // namespace orchard::sim
