#pragma once

// A uniform hash grid over 3D points for radius queries (fruit matching gates).

#include <Eigen/Core>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace orchard::metrics {

class PointGrid {
 public:
  // `points` must outlive the grid; `cell_m` > 0 (queries are fastest with radius <= cell_m).
  PointGrid(const std::vector<Eigen::Vector3d>& points, double cell_m);

  // Indices of the points within `radius_m` of `query` (distance <= radius), in increasing order.
  std::vector<int> Within(const Eigen::Vector3d& query, double radius_m) const;

  // Index of the nearest point within `radius_m`, or -1; ties go to the lower index.
  int Nearest(const Eigen::Vector3d& query, double radius_m) const;

 private:
  struct Cell {
    int64_t x, y, z;
    bool operator==(const Cell& o) const { return x == o.x && y == o.y && z == o.z; }
  };
  struct CellHash {
    size_t operator()(const Cell& c) const;
  };
  Cell CellOf(const Eigen::Vector3d& p) const;

  const std::vector<Eigen::Vector3d>& points_;
  double cell_m_;
  std::unordered_map<Cell, std::vector<int>, CellHash> cells_;
};

}  // namespace orchard::metrics
