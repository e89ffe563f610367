#pragma once

// The simulated detector's ground truth, one CSV row per detection of a frame:
// `image,stamp,label,u,v,area_px,visible_px,full_px,depth_m,fruits`. `u, v` is the mean of the
// detection's pixels in the `/fruit_masks` image (x right, y down, pixel centres at integers),
// `visible_px` / `full_px` the true visible and unoccluded pixels of its fruits (0 for a false
// positive), `depth_m` the first fruit's centre depth, `fruits` the fruit ids it covers,
// `;`-separated (two or more: merged; empty: a false positive). A detection whose pixels were all
// painted over by another has no row.

#include <string>

#include "fruit_masks.h"
#include "orchard_model.h"

namespace orchard::sim {

std::string DetectionCsvHeader();
void AppendDetectionRows(int image, double stamp, const FruitMasks& masks,
                         const OrchardModel& model, std::string& csv);

}  // namespace orchard::sim
