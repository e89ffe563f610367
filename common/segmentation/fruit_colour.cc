#include "segmentation/fruit_colour.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <vector>

namespace orchard::segmentation {

int LeafHue(const cv::Mat& hsv) {
  std::array<int, 181> histogram{};
  int total = 0;
  for (int y = 0; y < hsv.rows; y += 2) {
    const auto* row = hsv.ptr<cv::Vec3b>(y);
    for (int x = 0; x < hsv.cols; x += 2) {
      const cv::Vec3b p = row[x];
      if (p[0] < 25 || p[0] > 90 || p[1] < 60 || p[2] < 40) continue;
      ++histogram[p[0]];
      ++total;
    }
  }
  if (total < 200) return -1;
  int seen = 0;
  for (int h = 0; h <= 180; ++h) {
    seen += histogram[h];
    if (2 * seen >= total) return h;
  }
  return -1;
}

cv::Mat FruitColourClasses(const cv::Mat& bgr, const BuiltinOptions& o, cv::Mat& hsv,
                           int& green_high) {
  cv::cvtColor(bgr, hsv, cv::COLOR_BGR2HSV);
  int shift = 0;
  if (const int leaf = LeafHue(hsv); leaf >= 0) {
    shift = std::clamp(leaf - o.reference_leaf_hue, -o.max_hue_shift, o.max_hue_shift);
  }
  green_high = o.green_hue_high + shift;
  std::array<uint8_t, 256> hue_class{};
  for (int h = 0; h < 256; ++h) {
    if (h >= o.red_hue_low || h <= o.red_hue_high) {
      hue_class[h] = 1;
    } else if (h <= green_high) {
      hue_class[h] = 2;
    }
  }
  const int grow_high = green_high + o.grow_hue_margin;
  cv::Mat classes(bgr.size(), CV_8UC1);
  cv::Mat grow(bgr.size(), CV_8UC1);
  for (int y = 0; y < hsv.rows; ++y) {
    const auto* in = hsv.ptr<cv::Vec3b>(y);
    auto* out = classes.ptr<uint8_t>(y);
    auto* relaxed = grow.ptr<uint8_t>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      const cv::Vec3b p = in[x];
      const bool bright = p[2] >= o.min_value;
      uint8_t c = bright ? hue_class[p[0]] : 0;
      relaxed[x] =
          bright && p[1] >= o.grow_min_saturation && (p[0] >= o.red_hue_low || p[0] <= grow_high);
      if (c == 1 && p[1] < o.red_min_saturation) c = 0;
      if (c == 2 && p[1] < o.green_min_saturation) c = 0;
      out[x] = c;
    }
  }
  cv::Mat labels;
  const int count = cv::connectedComponents(grow, labels, 8, CV_32S);
  std::vector<uint8_t> seeded(static_cast<size_t>(count), 0);
  for (int y = 0; y < labels.rows; ++y) {
    const auto* l = labels.ptr<int32_t>(y);
    const auto* c = classes.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (c[x]) seeded[l[x]] = 1;
    }
  }
  for (int y = 0; y < labels.rows; ++y) {
    const auto* l = labels.ptr<int32_t>(y);
    const auto* in = hsv.ptr<cv::Vec3b>(y);
    auto* c = classes.ptr<uint8_t>(y);
    for (int x = 0; x < labels.cols; ++x) {
      if (c[x] || l[x] == 0 || !seeded[l[x]]) continue;
      const int h = in[x][0];
      c[x] = h >= o.red_hue_low || h <= o.red_hue_high ? 1 : 2;
    }
  }
  return classes;
}

}  // namespace orchard::segmentation
