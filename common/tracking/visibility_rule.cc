#include "tracking/visibility_rule.h"

#include <algorithm>

namespace orchard::tracking {

int WellSeenObservations(const Track& track, double diameter_m, double fx, double min_fraction) {
  constexpr double kPi = 3.14159265358979323846;
  int count = 0;
  for (const fusion::Observation& o : track.observations) {
    if (o.depth_m <= 0.0) continue;
    const double radius_px = 0.5 * fx * diameter_m / o.depth_m;
    if (o.area_px >= min_fraction * kPi * radius_px * radius_px) ++count;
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
