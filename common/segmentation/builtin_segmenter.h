#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "segmentation/builtin_options.h"
#include "segmentation/segmenter.h"

namespace orchard::segmentation {

// Red and green apples from colour, shape and shading cues, no weights: a fruit-colour mask
// (red hues, or a yellow-green band on the yellow side of the image's leaf greens), split into
// discs at distance-transform peaks, kept when round enough and shaded like a sphere.
class BuiltinSegmenter : public Segmenter {
 public:
  BuiltinSegmenter(const BuiltinOptions& options, int min_area_px)
      : options_(options), min_area_px_(min_area_px) {}
  absl::StatusOr<std::vector<Instance>> Segment(const cv::Mat& bgr) const override;
  // Segment, also returning each disc part that was dropped and why ("area", "fill", "hue",
  // "shading", "fragment"; `reasons[i]` belongs to `rejected[i]`): for evaluating the cues.
  absl::StatusOr<std::vector<Instance>> SegmentTraced(const cv::Mat& bgr,
                                                      std::vector<Instance>* rejected,
                                                      std::vector<std::string>* reasons) const;
  std::string Name() const override { return "builtin"; }

 private:
  BuiltinOptions options_;
  int min_area_px_;
};

}  // namespace orchard::segmentation
