#include "segmentation/onnx_options.h"

namespace orchard::segmentation {

absl::Status OnnxOptions::Validate() const {
  if (input_size < 32 || input_size % 32 != 0) {
    return absl::InvalidArgumentError("onnx input_size must be a positive multiple of 32");
  }
  if (!(score_threshold >= 0.0f && score_threshold < 1.0f)) {
    return absl::InvalidArgumentError("onnx score_threshold must be in [0, 1)");
  }
  if (!(nms_iou > 0.0f && nms_iou <= 1.0f)) {
    return absl::InvalidArgumentError("onnx nms_iou must be in (0, 1]");
  }
  if (!(mask_threshold > 0.0f && mask_threshold < 1.0f)) {
    return absl::InvalidArgumentError("onnx mask_threshold must be in (0, 1)");
  }
  for (int c : fruit_classes) {
    if (c < 0) return absl::InvalidArgumentError("onnx fruit_classes must be >= 0");
  }
  return absl::OkStatus();
}

}  // namespace orchard::segmentation
