#include "segmentation/onnx_segmenter.h"

#include <filesystem>

#include "segmentation/yolov8_seg_decode.h"

namespace orchard::segmentation {

absl::StatusOr<std::unique_ptr<OnnxSegmenter>> OnnxSegmenter::Load(const std::string& model_path,
                                                                   const OnnxOptions& options,
                                                                   int min_area_px) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  std::error_code error;
  if (!std::filesystem::is_regular_file(model_path, error)) {
    return absl::NotFoundError("ONNX model not found: " + model_path);
  }
  try {
    cv::dnn::Net net = cv::dnn::readNetFromONNX(model_path);
    if (net.empty()) return absl::InvalidArgumentError("cannot read ONNX model " + model_path);
    net.setPreferableBackend(cv::dnn::DNN_BACKEND_OPENCV);
    net.setPreferableTarget(cv::dnn::DNN_TARGET_CPU);
    return std::unique_ptr<OnnxSegmenter>(new OnnxSegmenter(std::move(net), options, min_area_px));
  } catch (const cv::Exception& e) {
    return absl::InvalidArgumentError("cannot read ONNX model " + model_path + ": " + e.what());
  }
}

absl::StatusOr<std::vector<Instance>> OnnxSegmenter::Segment(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("the onnx backend needs a CV_8UC3 BGR image");
  }
  const Letterbox letterbox = ComputeLetterbox(bgr.size(), options_.input_size);
  const cv::Mat input = LetterboxImage(bgr, letterbox);
  std::vector<cv::Mat> outputs;
  try {
    const cv::Mat blob = cv::dnn::blobFromImage(input, 1.0 / 255.0, cv::Size(), cv::Scalar(),
                                                /*swapRB=*/true, /*crop=*/false);
    std::lock_guard<std::mutex> lock(mutex_);
    net_.setInput(blob);
    net_.forward(outputs, std::vector<std::string>{"output0", "output1"});
  } catch (const cv::Exception& e) {
    return absl::InternalError(std::string("ONNX inference failed: ") + e.what());
  }
  if (outputs.size() != 2) return absl::InternalError("the model must give output0 and output1");
  return DecodeYolov8Seg(outputs[0], outputs[1], letterbox, options_, min_area_px_);
}

}  // namespace orchard::segmentation
