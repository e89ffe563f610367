#pragma once

#include <memory>
#include <mutex>
#include <opencv2/dnn.hpp>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "segmentation/onnx_options.h"
#include "segmentation/segmenter.h"

namespace orchard::segmentation {

// A YOLOv8-seg ONNX model (outputs `output0` and `output1`) run through OpenCV DNN on the CPU.
// Segment is serialised by a mutex (one network, one forward at a time).
class OnnxSegmenter : public Segmenter {
 public:
  static absl::StatusOr<std::unique_ptr<OnnxSegmenter>> Load(const std::string& model_path,
                                                             const OnnxOptions& options,
                                                             int min_area_px);

  absl::StatusOr<std::vector<Instance>> Segment(const cv::Mat& bgr) const override;
  std::string Name() const override { return "onnx"; }

 private:
  OnnxSegmenter(cv::dnn::Net net, const OnnxOptions& options, int min_area_px)
      : net_(std::move(net)), options_(options), min_area_px_(min_area_px) {}

  mutable std::mutex mutex_;
  mutable cv::dnn::Net net_;
  OnnxOptions options_;
  int min_area_px_;
};

}  // namespace orchard::segmentation
