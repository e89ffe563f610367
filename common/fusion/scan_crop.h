#pragma once

#include "fusion/sensor_data.h"

namespace orchard::fusion {

// Drops returns beyond `range_m` (and at the origin) in place, keeping point times aligned.
void CropRange(LidarScan* scan, double range_m);

}  // namespace orchard::fusion
