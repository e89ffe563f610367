#include "fusion/scan_crop.h"

namespace orchard::fusion {

void CropRange(LidarScan* scan, double range_m) {
  const float r2 = static_cast<float>(range_m * range_m);
  size_t kept = 0;
  const bool timed = scan->time_offset_s.size() == scan->points.size();
  for (size_t i = 0; i < scan->points.size(); ++i) {
    const float d2 = scan->points[i].squaredNorm();
    if (d2 > r2 || d2 < 1e-6f) continue;
    scan->points[kept] = scan->points[i];
    if (timed) scan->time_offset_s[kept] = scan->time_offset_s[i];
    ++kept;
  }
  scan->points.resize(kept);
  if (timed) scan->time_offset_s.resize(kept);
}

}  // namespace orchard::fusion
