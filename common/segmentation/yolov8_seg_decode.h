#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "absl/status/statusor.h"
#include "segmentation/instance.h"
#include "segmentation/onnx_options.h"

namespace orchard::segmentation {

// How an image of `original` size sits in the model's square input: scaled by `scale`, then
// offset by (pad_x, pad_y). Input pixel = original pixel * scale + pad (pixel corners).
struct Letterbox {
  cv::Size original;
  int input_size = 640;
  double scale = 1.0;
  int pad_x = 0;
  int pad_y = 0;
};

Letterbox ComputeLetterbox(cv::Size original, int input_size);

// The image resized into the letterbox, padded with gray 114 (as Ultralytics does).
cv::Mat LetterboxImage(const cv::Mat& bgr, const Letterbox& letterbox);

// Decodes YOLOv8-seg outputs into instances of the original image.
// `output0`: CV_32F [1, 4 + nc + nm, N] (cx, cy, w, h in input pixels, nc class scores, nm mask
// coefficients); `output1`: CV_32F [1, nm, mh, mw] prototypes covering the input square.
// Per candidate the best class is taken; candidates whose best class is not a fruit class or
// whose score is below the threshold are dropped; class-agnostic NMS; the mask is
// sigmoid(coefficients . prototypes) sampled bilinearly at each original pixel of the box,
// thresholded. Instances come best score first, label = rank + 1; masks with fewer than
// `min_area_px` pixels are dropped.
absl::StatusOr<std::vector<Instance>> DecodeYolov8Seg(const cv::Mat& output0,
                                                      const cv::Mat& output1,
                                                      const Letterbox& letterbox,
                                                      const OnnxOptions& options, int min_area_px);

}  // namespace orchard::segmentation
