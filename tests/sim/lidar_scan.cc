#include "lidar_scan.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "random.h"

namespace orchard::sim {
namespace {

double Reflectivity(Material material) {
  switch (material) {
    case Material::kGround:
      return 25;
    case Material::kWood:
      return 30;
    case Material::kPost:
      return 60;
    case Material::kWire:
      return 90;
    case Material::kLeaf:
      return 45;
    case Material::kFruit:
      return 55;
    default:
      return 0;
  }
}

}  // namespace

void SimulateScan(const RayCaster& caster, const OusterBeams& beams, const Trajectory& trajectory,
                  const geometry::Pose& body_from_lidar, double start_time_s, const SimKnobs& knobs,
                  uint64_t noise_key, LidarScan& scan) {
  scan.start_time_s = start_time_s;
  scan.rows = beams.rows;
  scan.columns = beams.columns;
  scan.points.resize(static_cast<size_t>(beams.rows) * beams.columns);
  const double period = 1.0 / knobs.lidar_rate_hz;
  tbb::parallel_for(0, beams.columns, [&](int v) {
    const double dt = period * v / beams.columns;
    const geometry::Pose world_from_lidar =
        trajectory.WorldFromBody(start_time_s + dt) * body_from_lidar;
    const uint32_t t_ns = static_cast<uint32_t>(std::lround(dt * 1e9));
    for (int u = 0; u < beams.rows; ++u) {
      const size_t i = static_cast<size_t>(u) * beams.columns + v;
      OusterPoint& p = scan.points[i];
      p = OusterPoint{};
      p.t = t_ns;
      p.ring = static_cast<uint16_t>(u);
      const uint64_t key = HashKey(noise_key, i);
      p.ambient = static_cast<uint16_t>(40 + 4 * (beams.rows - u) + (HashUniform(key + 3) < 0.1));
      const Eigen::Vector3d origin = world_from_lidar * beams.offset[i];
      const Eigen::Vector3d dir = world_from_lidar.linear() * beams.direction[i];
      const Hit hit = caster.Cast(origin, dir, 1e-6, knobs.lidar_max_range_m);
      if (hit.material == Material::kNone) continue;
      const double cos_incidence = std::abs(hit.normal.dot(dir));
      if (HashUniform(key) < knobs.lidar_dropout || cos_incidence < 0.03) continue;
      const double range = hit.t + knobs.lidar_range_noise_m * HashNormal(key + 1);
      if (range < knobs.lidar_min_range_m) continue;
      const Eigen::Vector3d xyz = beams.offset[i] + range * beams.direction[i];
      p.x = static_cast<float>(xyz.x());
      p.y = static_cast<float>(xyz.y());
      p.z = static_cast<float>(xyz.z());
      p.range = static_cast<uint32_t>(std::lround(range * 1000.0));
      const double reflectivity = Reflectivity(hit.material) * (0.85 + 0.3 * HashUniform(key + 2));
      p.reflectivity = static_cast<uint16_t>(std::min(255.0, reflectivity));
      const double signal = reflectivity * 400.0 * cos_incidence / std::max(0.25, range * range);
      p.intensity =
          static_cast<float>(std::floor(std::min(65535.0, signal + 3.0 * HashUniform(key + 4))));
    }
  });
}

}  // namespace orchard::sim
