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
  // What detection k shows, at [k - 1].
  struct LabelTruth {
    std::vector<int> fruits;  // model fruit indices: more than one when merged, none for a false
                              // positive
    int visible_px = 0;       // the sum of their FruitView::visible_px
    int full_px = 0;          // and of their FruitView::full_px
    double depth_m = 0.0;     // the first one's centre depth (0: none)
  };
  std::vector<LabelTruth> label_truth;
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
