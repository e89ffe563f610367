#include "segmentation/tight_instance.h"

#include <opencv2/imgproc.hpp>

namespace orchard::segmentation {

std::optional<Instance> TightInstance(const cv::Mat& mask, cv::Point origin, int min_area_px) {
  if (mask.empty()) return std::nullopt;
  const int area = cv::countNonZero(mask);
  if (area == 0 || area < min_area_px) return std::nullopt;
  const cv::Rect local = cv::boundingRect(mask);
  Instance inst;
  inst.box = local + origin;
  inst.mask = mask(local) != 0;
  inst.area_px = area;
  return inst;
}

}  // namespace orchard::segmentation
