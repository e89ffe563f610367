#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <vector>

#include "segmentation/instance.h"
#include "segmentation/segmenter.h"

namespace orchard::segmentation {

// Instances of a label image (CV_16UC1: 0 background, k = instance k, as on `/fruit_masks`),
// in increasing k, each with its tight box, a box-sized mask, area and label k. Labels with
// fewer than `min_area_px` pixels are dropped. One pass over the image plus one per box.
std::vector<Instance> InstancesFromLabels(const cv::Mat& labels, int min_area_px);

// The "masks" backend: Segment takes the label image itself (CV_16UC1), not a colour image.
class LabelMaskSegmenter : public Segmenter {
 public:
  explicit LabelMaskSegmenter(int min_area_px) : min_area_px_(min_area_px) {}
  absl::StatusOr<std::vector<Instance>> Segment(const cv::Mat& labels) const override;
  std::string Name() const override { return "masks"; }

 private:
  int min_area_px_;
};

}  // namespace orchard::segmentation
