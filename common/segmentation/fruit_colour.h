#pragma once

#include <opencv2/core.hpp>

#include "segmentation/builtin_options.h"

namespace orchard::segmentation {

// Per pixel of a BGR image: 1 where the colour is red fruit, 2 where it is blushed, yellow
// or yellow-green fruit, 0 elsewhere (CV_8UC1). `hsv` receives the image in HSV (H 0-180) for
// later cues, `green_high` the upper hue of the band after the leaf-hue shift.
cv::Mat FruitColourClasses(const cv::Mat& bgr, const BuiltinOptions& options, cv::Mat& hsv,
                           int& green_high);

// The median hue of the image's foliage (saturated greens, hue 25-90), or -1 when the image
// has too little of it.
int LeafHue(const cv::Mat& hsv);

}  // namespace orchard::segmentation
