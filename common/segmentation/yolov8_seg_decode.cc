#include "segmentation/yolov8_seg_decode.h"

#include <algorithm>
#include <cmath>
#include <opencv2/dnn.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "segmentation/tight_instance.h"

namespace orchard::segmentation {

Letterbox ComputeLetterbox(cv::Size original, int input_size) {
  Letterbox lb;
  lb.original = original;
  lb.input_size = input_size;
  lb.scale = std::min(static_cast<double>(input_size) / original.width,
                      static_cast<double>(input_size) / original.height);
  const int w = static_cast<int>(std::lround(original.width * lb.scale));
  const int h = static_cast<int>(std::lround(original.height * lb.scale));
  lb.pad_x = (input_size - w) / 2;
  lb.pad_y = (input_size - h) / 2;
  return lb;
}

cv::Mat LetterboxImage(const cv::Mat& bgr, const Letterbox& lb) {
  cv::Mat out(lb.input_size, lb.input_size, bgr.type(), cv::Scalar::all(114));
  const int w = static_cast<int>(std::lround(lb.original.width * lb.scale));
  const int h = static_cast<int>(std::lround(lb.original.height * lb.scale));
  cv::resize(bgr, out(cv::Rect(lb.pad_x, lb.pad_y, w, h)), cv::Size(w, h), 0, 0, cv::INTER_LINEAR);
  return out;
}

absl::StatusOr<std::vector<Instance>> DecodeYolov8Seg(const cv::Mat& output0,
                                                      const cv::Mat& output1, const Letterbox& lb,
                                                      const OnnxOptions& options, int min_area_px) {
  if (output0.dims != 3 || output0.size[0] != 1 || output0.type() != CV_32F) {
    return absl::InvalidArgumentError("output0 must be CV_32F [1, 4 + nc + nm, N]");
  }
  if (output1.dims != 4 || output1.size[0] != 1 || output1.type() != CV_32F) {
    return absl::InvalidArgumentError("output1 must be CV_32F [1, nm, mh, mw]");
  }
  const int channels = output0.size[1];
  const int anchors = output0.size[2];
  const int nm = output1.size[1];
  const int mh = output1.size[2];
  const int mw = output1.size[3];
  const int nc = channels - 4 - nm;
  if (nc < 1) {
    return absl::InvalidArgumentError("output0 has " + std::to_string(channels) +
                                      " channels: fewer than 4 + 1 class + " + std::to_string(nm) +
                                      " mask coefficients");
  }
  const cv::Mat out0 = output0.isContinuous() ? output0 : output0.clone();
  const cv::Mat out1 = output1.isContinuous() ? output1 : output1.clone();
  const cv::Mat pred(channels, anchors, CV_32F, const_cast<uchar*>(out0.ptr()));
  const cv::Mat protos(nm, mh * mw, CV_32F, const_cast<uchar*>(out1.ptr()));

  std::vector<bool> fruit(static_cast<size_t>(nc), options.fruit_classes.empty());
  for (int c : options.fruit_classes) {
    if (c >= 0 && c < nc) fruit[static_cast<size_t>(c)] = true;
  }
  std::vector<cv::Rect2d> boxes;
  std::vector<float> scores;
  std::vector<int> index;
  for (int n = 0; n < anchors; ++n) {
    int best = 0;
    float best_score = pred.at<float>(4, n);
    for (int c = 1; c < nc; ++c) {
      const float s = pred.at<float>(4 + c, n);
      if (s > best_score) {
        best_score = s;
        best = c;
      }
    }
    if (!fruit[static_cast<size_t>(best)] || best_score < options.score_threshold) continue;
    const double cx = pred.at<float>(0, n), cy = pred.at<float>(1, n);
    const double w = pred.at<float>(2, n), h = pred.at<float>(3, n);
    boxes.emplace_back(cx - 0.5 * w, cy - 0.5 * h, w, h);
    scores.push_back(best_score);
    index.push_back(n);
  }
  std::vector<int> keep;
  cv::dnn::NMSBoxes(boxes, scores, options.score_threshold, options.nms_iou, keep);
  std::sort(keep.begin(), keep.end(), [&](int a, int b) { return scores[a] > scores[b]; });

  const double logit_threshold = std::log(options.mask_threshold / (1.0 - options.mask_threshold));
  const double stride_x = static_cast<double>(lb.input_size) / mw;
  const double stride_y = static_cast<double>(lb.input_size) / mh;
  const cv::Rect image(0, 0, lb.original.width, lb.original.height);
  std::vector<Instance> out;
  for (int k : keep) {
    const cv::Rect2d& b = boxes[static_cast<size_t>(k)];
    const double x0 = (b.x - lb.pad_x) / lb.scale, y0 = (b.y - lb.pad_y) / lb.scale;
    const double x1 = (b.x + b.width - lb.pad_x) / lb.scale;
    const double y1 = (b.y + b.height - lb.pad_y) / lb.scale;
    const cv::Point p0(static_cast<int>(std::floor(x0)), static_cast<int>(std::floor(y0)));
    const cv::Point p1(static_cast<int>(std::ceil(x1)), static_cast<int>(std::ceil(y1)));
    const cv::Rect box = cv::Rect(p0, p1) & image;
    if (box.empty()) continue;

    cv::Mat coeffs(1, nm, CV_32F);
    for (int m = 0; m < nm; ++m) coeffs.at<float>(0, m) = pred.at<float>(4 + nc + m, index[k]);
    const cv::Mat logits = cv::Mat(coeffs * protos).reshape(1, mh);
    // Box pixel (x, y) -> prototype coordinate, pixel centres to pixel centres.
    const double ax = lb.scale / stride_x, ay = lb.scale / stride_y;
    const cv::Matx23d to_proto(ax, 0, ((box.x + 0.5) * lb.scale + lb.pad_x) / stride_x - 0.5,  //
                               0, ay, ((box.y + 0.5) * lb.scale + lb.pad_y) / stride_y - 0.5);
    cv::Mat sampled;
    cv::warpAffine(logits, sampled, to_proto, box.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP,
                   cv::BORDER_REPLICATE);
    // Crop to the box: pixel centres outside the box (in original coordinates) are background.
    cv::Mat mask = sampled > logit_threshold;
    for (int y = 0; y < box.height; ++y) {
      const double v = box.y + y + 0.5;
      auto* row = mask.ptr<uint8_t>(y);
      for (int x = 0; x < box.width; ++x) {
        const double u = box.x + x + 0.5;
        if (u < x0 || u > x1 || v < y0 || v > y1) row[x] = 0;
      }
    }
    std::optional<Instance> inst = TightInstance(mask, box.tl(), min_area_px);
    if (!inst) continue;
    inst->score = scores[static_cast<size_t>(k)];
    inst->label = static_cast<int>(out.size()) + 1;
    out.push_back(std::move(*inst));
  }
  return out;
}

}  // namespace orchard::segmentation
