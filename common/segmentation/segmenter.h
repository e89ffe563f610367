#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "segmentation/builtin_options.h"
#include "segmentation/instance.h"
#include "segmentation/onnx_options.h"

namespace orchard::segmentation {

// One image in, its fruit instances out. Implementations are immutable after construction, so
// one object may serve several threads only if the backend says so (the ONNX one does not).
class Segmenter {
 public:
  virtual ~Segmenter() = default;
  // `bgr`: CV_8UC3, BGR order. Instances below the backend's minimum area are dropped.
  virtual absl::StatusOr<std::vector<Instance>> Segment(const cv::Mat& bgr) const = 0;
  virtual std::string Name() const = 0;
};

struct SegmenterOptions {
  std::string backend = "builtin";  // builtin | onnx | masks
  std::string model_path;           // the ONNX file (backend onnx)
  int min_area_px = 12;             // smaller instances are dropped
  BuiltinOptions builtin;
  OnnxOptions onnx;

  absl::Status Validate() const;
};

// The backend `options.backend` names. "masks" segments nothing by itself: its Segment fails;
// callers with a mask image use InstancesFromLabels (label_masks.h).
absl::StatusOr<std::unique_ptr<Segmenter>> MakeSegmenter(const SegmenterOptions& options);

}  // namespace orchard::segmentation
