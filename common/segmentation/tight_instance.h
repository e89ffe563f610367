#pragma once

#include <opencv2/core.hpp>
#include <optional>

#include "segmentation/instance.h"

namespace orchard::segmentation {

// The instance of the non-zero pixels of `mask` (CV_8UC1, placed at `origin` in the image):
// box tight around them, mask cropped to it and set to 255/0, area counted; nullopt when
// `mask` is empty or has fewer than `min_area_px` pixels.
std::optional<Instance> TightInstance(const cv::Mat& mask, cv::Point origin, int min_area_px);

}  // namespace orchard::segmentation
