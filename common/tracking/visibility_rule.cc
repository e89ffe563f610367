#include "tracking/visibility_rule.h"

#include <algorithm>

namespace orchard::tracking {

int WellSeenObservations(const Track& track, double diameter_m, double fx, double min_fraction,
                         int filled_gap_frames) {
  constexpr double kPi = 3.14159265358979323846;
  int count = 0;
  const fusion::Observation* previous = nullptr;  // the last observation, when well seen
  for (const fusion::Observation& o : track.observations) {
    const double radius_px = o.depth_m > 0.0 ? 0.5 * fx * diameter_m / o.depth_m : 0.0;
    const bool well = o.depth_m > 0.0 && o.area_px >= min_fraction * kPi * radius_px * radius_px;
    if (well) {
      ++count;
      if (previous != nullptr) {
        const int64_t gap = o.frame - previous->frame - 1;
        if (gap > 0 && gap <= filled_gap_frames) count += static_cast<int>(gap);
      }
    }
    previous = well ? &o : nullptr;
  }
  return count;
}

double DiameterFloor(std::vector<double> diameters_m, double fraction) {
  if (diameters_m.empty()) return 0.0;
  const auto middle = diameters_m.begin() + diameters_m.size() / 2;
  std::nth_element(diameters_m.begin(), middle, diameters_m.end());
  return fraction * *middle;
}

}  // namespace orchard::tracking
