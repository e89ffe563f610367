#include "metrics/point_grid.h"

#include <algorithm>
#include <cmath>

namespace orchard::metrics {

size_t PointGrid::CellHash::operator()(const Cell& c) const {
  uint64_t h = static_cast<uint64_t>(c.x) * 0x9E3779B97F4A7C15ull;
  h ^= static_cast<uint64_t>(c.y) * 0xC2B2AE3D27D4EB4Full + (h << 6) + (h >> 2);
  h ^= static_cast<uint64_t>(c.z) * 0x165667B19E3779F9ull + (h << 6) + (h >> 2);
  return static_cast<size_t>(h);
}

PointGrid::PointGrid(const std::vector<Eigen::Vector3d>& points, double cell_m)
    : points_(points), cell_m_(cell_m) {
  for (int i = 0; i < static_cast<int>(points.size()); ++i) cells_[CellOf(points[i])].push_back(i);
}

PointGrid::Cell PointGrid::CellOf(const Eigen::Vector3d& p) const {
  return {static_cast<int64_t>(std::floor(p.x() / cell_m_)),
          static_cast<int64_t>(std::floor(p.y() / cell_m_)),
          static_cast<int64_t>(std::floor(p.z() / cell_m_))};
}

std::vector<int> PointGrid::Within(const Eigen::Vector3d& query, double radius_m) const {
  std::vector<int> found;
  const int64_t reach = static_cast<int64_t>(std::ceil(radius_m / cell_m_));
  const Cell centre = CellOf(query);
  const double r2 = radius_m * radius_m;
  for (int64_t dx = -reach; dx <= reach; ++dx) {
    for (int64_t dy = -reach; dy <= reach; ++dy) {
      for (int64_t dz = -reach; dz <= reach; ++dz) {
        const auto it = cells_.find({centre.x + dx, centre.y + dy, centre.z + dz});
        if (it == cells_.end()) continue;
        for (int i : it->second) {
          if ((points_[i] - query).squaredNorm() <= r2) found.push_back(i);
        }
      }
    }
  }
  std::sort(found.begin(), found.end());
  return found;
}

int PointGrid::Nearest(const Eigen::Vector3d& query, double radius_m) const {
  int best = -1;
  double best_d2 = 0.0;
  for (int i : Within(query, radius_m)) {
    const double d2 = (points_[i] - query).squaredNorm();
    if (best < 0 || d2 < best_d2) {
      best = i;
      best_d2 = d2;
    }
  }
  return best;
}

}  // namespace orchard::metrics
