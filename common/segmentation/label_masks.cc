#include "segmentation/label_masks.h"

#include <algorithm>
#include <climits>
#include <cstdint>

namespace orchard::segmentation {
namespace {

struct Extent {
  int x0 = INT_MAX, y0 = INT_MAX, x1 = -1, y1 = -1;
  int area = 0;
};

}  // namespace

std::vector<Instance> InstancesFromLabels(const cv::Mat& labels, int min_area_px) {
  std::vector<Instance> out;
  if (labels.empty() || labels.type() != CV_16UC1) return out;
  std::vector<Extent> extents;
  for (int y = 0; y < labels.rows; ++y) {
    const auto* row = labels.ptr<uint16_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      const uint16_t k = row[x];
      if (k == 0) continue;
      if (k >= extents.size()) extents.resize(static_cast<size_t>(k) + 1);
      Extent& e = extents[k];
      e.x0 = std::min(e.x0, x);
      e.x1 = std::max(e.x1, x);
      e.y0 = std::min(e.y0, y);
      e.y1 = std::max(e.y1, y);
      ++e.area;
    }
  }
  for (size_t k = 1; k < extents.size(); ++k) {
    const Extent& e = extents[k];
    if (e.area == 0 || e.area < min_area_px) continue;
    Instance inst;
    inst.box = cv::Rect(e.x0, e.y0, e.x1 - e.x0 + 1, e.y1 - e.y0 + 1);
    inst.mask = labels(inst.box) == static_cast<double>(k);
    inst.area_px = e.area;
    inst.label = static_cast<int>(k);
    out.push_back(std::move(inst));
  }
  return out;
}

absl::StatusOr<std::vector<Instance>> LabelMaskSegmenter::Segment(const cv::Mat& labels) const {
  if (labels.empty() || labels.type() != CV_16UC1) {
    return absl::InvalidArgumentError("the masks backend needs a CV_16UC1 label image");
  }
  return InstancesFromLabels(labels, min_area_px_);
}

}  // namespace orchard::segmentation
