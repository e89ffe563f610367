#pragma once

// One instance mask of one image: what every segmentation backend returns.

#include <opencv2/core.hpp>

namespace orchard::segmentation {

struct Instance {
  cv::Rect box;      // pixels of the image, clipped to it; the mask covers exactly this box
  cv::Mat mask;      // CV_8UC1, box.size(), 255 inside the instance, 0 outside
  float score = 1.0f;
  int area_px = 0;   // non-zero pixels of `mask`
  int label = 0;     // the backend's own id of the instance in this image (mask topic: k)
};

}  // namespace orchard::segmentation
