#include "tracking/visibility_rule.h"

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

}  // namespace orchard::tracking
