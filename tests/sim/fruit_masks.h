#pragma once

#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "camera_renderer.h"
#include "knobs.h"
#include "orchard_model.h"

namespace orchard::sim {

struct FruitMasks {
  cv::Mat labels;  // CV_16U: 0 background, k = detection k
  // At [k - 1]: the model fruit indices of detection k (more than one when merged; none for a
  // false positive).
  std::vector<std::vector<int>> label_fruits;
  // At [k - 1]: the sum over those fruits of their visible and unoccluded pixels
  // (FruitView::visible_px, full_px) and the first one's centre depth, metres (0: none).
  std::vector<int> label_visible_px, label_full_px;
  std::vector<double> label_depth_m;
  int detections = 0;
  int missed = 0;
  int false_positives = 0;
  int merged = 0;
};

// What an instance segmentation model would output for a frame: the true visible masks with
// misses, false positives on leaves, merged touching fruits, boundary leakage and noise.
FruitMasks MakeFruitMasks(const CameraFrame& frame, const OrchardModel& model,
                          const SimKnobs& knobs, double typical_radius_px, uint64_t key);

}  // namespace orchard::sim
