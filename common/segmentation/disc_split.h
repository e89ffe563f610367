#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace orchard::segmentation {

// One disc found in a binary blob: its centre (the distance-transform peak) and radius.
struct Disc {
  cv::Point center;
  float radius = 0.0f;
};

// Splits one blob (CV_8UC1, non-zero inside) into touching discs: peaks of its distance
// transform of at least `min_radius`, peaks nearer than `merge_ratio` x the larger radius
// merged, then each pixel given to the disc it lies deepest in (max of radius - distance to
// centre) among those within twice their radius. `parts` receives a CV_32S map: disc index + 1,
// 0 outside the blob or beyond every disc's reach.
std::vector<Disc> SplitIntoDiscs(const cv::Mat& blob, double min_radius, double merge_ratio,
                                 cv::Mat& parts);

}  // namespace orchard::segmentation
