#pragma once

#include <vector>

#include "absl/status/status.h"

namespace orchard::segmentation {

// YOLOv8-seg inference and decoding (see yolov8_seg_decode.h).
struct OnnxOptions {
  int input_size = 640;           // square letterbox side the model was exported with
  float score_threshold = 0.25f;  // best class score to keep a box
  float nms_iou = 0.45f;
  float mask_threshold = 0.5f;     // on sigmoid(coefficients . prototypes)
  std::vector<int> fruit_classes;  // class ids that count as fruit; empty: all

  absl::Status Validate() const;
};

}  // namespace orchard::segmentation
