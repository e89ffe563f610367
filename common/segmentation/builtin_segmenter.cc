#include "segmentation/builtin_segmenter.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "segmentation/disc_split.h"
#include "segmentation/fruit_colour.h"
#include "segmentation/tight_instance.h"

namespace orchard::segmentation {
namespace {

// The blob with its holes (specular highlights, stems) filled.
cv::Mat FillHoles(const cv::Mat& blob) {
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(blob, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
  cv::Mat filled = cv::Mat::zeros(blob.size(), CV_8UC1);
  cv::drawContours(filled, contours, -1, cv::Scalar(255), cv::FILLED);
  return filled;
}

struct Shading {
  double spread = 0.0;    // (p90 - p10) / median
  double specular = 0.0;  // (max - median) / median
};

Shading MeasureShading(const cv::Mat& value, const cv::Mat& mask) {
  std::vector<uint8_t> v;
  for (int y = 0; y < mask.rows; ++y) {
    const auto* m = mask.ptr<uint8_t>(y);
    const auto* p = value.ptr<uint8_t>(y);
    for (int x = 0; x < mask.cols; ++x) {
      if (m[x]) v.push_back(p[x]);
    }
  }
  if (v.size() < 4) return {};
  std::sort(v.begin(), v.end());
  const double p10 = v[v.size() / 10], p50 = v[v.size() / 2];
  const double p90 = v[v.size() - 1 - v.size() / 10];
  const double median = std::max(1.0, p50);
  return {(p90 - p10) / median, (v.back() - p50) / median};
}

// Fruit-colour blobs at the working scale, split into discs, filtered by shape, colour and
// shading, returned at full size (labels unset).
std::vector<Instance> FindFruit(const cv::Mat& bgr, const BuiltinOptions& o, int min_area_px) {
  const double s = o.work_scale;
  cv::Mat work = bgr;
  if (s < 1.0) cv::resize(bgr, work, cv::Size(), s, s, cv::INTER_AREA);

  cv::Mat hsv;
  int green_high = 0;
  const cv::Mat classes = FruitColourClasses(work, o, hsv, green_high);
  cv::Mat fruit = classes > 0;
  const cv::Mat cross =
      cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(o.morph_size, o.morph_size));
  cv::morphologyEx(fruit, fruit, cv::MORPH_OPEN, cross);
  cv::morphologyEx(fruit, fruit, cv::MORPH_CLOSE, cross);
  cv::Mat value;
  cv::cvtColor(work, value, cv::COLOR_BGR2GRAY);

  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(fruit, labels, stats, centroids, 8, CV_32S);
  const double min_work_area = std::max(4.0, min_area_px * s * s);
  const cv::Rect full_image(0, 0, bgr.cols, bgr.rows);
  std::vector<Instance> out;
  for (int c = 1; c < count; ++c) {
    if (stats.at<int>(c, cv::CC_STAT_AREA) < min_work_area) continue;
    const cv::Rect box(stats.at<int>(c, cv::CC_STAT_LEFT), stats.at<int>(c, cv::CC_STAT_TOP),
                       stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
    const cv::Mat blob = FillHoles(labels(box) == c);
    cv::Mat parts;
    const std::vector<Disc> discs =
        SplitIntoDiscs(blob, o.min_radius_px, o.peak_merge_ratio, parts);
    for (size_t d = 0; d < discs.size(); ++d) {
      const cv::Mat part = parts == static_cast<int>(d) + 1;
      const int area = cv::countNonZero(part);
      if (area < min_work_area) continue;
      const double r = discs[d].radius;
      if (area > o.max_area_to_disc * M_PI * r * r) continue;
      std::vector<cv::Point> points;
      cv::findNonZero(part, points);
      cv::Point2f centre;
      float enclosing = 0.0f;
      cv::minEnclosingCircle(points, centre, enclosing);
      const double fill = area / (M_PI * std::max(0.5f, enclosing) * std::max(0.5f, enclosing));
      if (fill < o.min_circle_fill) continue;
      const Shading shading = MeasureShading(value(box), part);
      const double sphere = std::max(shading.spread, shading.specular);
      double red = 0.0, hue = 0.0;
      for (const cv::Point& p : points) {
        red += classes.at<uint8_t>(p + box.tl()) == 1;
        const int h = hsv.at<cv::Vec3b>(p + box.tl())[0];
        hue += h >= o.red_hue_low ? h - 180 : h;
      }
      red /= points.size();
      hue /= points.size();
      if (hue > green_high + o.max_mean_hue_margin) continue;
      const double colour = std::max(red, 1.0 - red);
      if (sphere < o.min_shading && colour < o.strong_colour) continue;

      // Back to full size: the part's box scaled up, its mask resampled.
      const cv::Rect local = cv::boundingRect(part);
      const cv::Rect work_box = local + box.tl();
      const cv::Rect full_box =
          cv::Rect(cv::Point(static_cast<int>(std::floor(work_box.x / s)),
                             static_cast<int>(std::floor(work_box.y / s))),
                   cv::Point(static_cast<int>(std::ceil(work_box.br().x / s)),
                             static_cast<int>(std::ceil(work_box.br().y / s)))) &
          full_image;
      if (full_box.empty()) continue;
      cv::Mat full_mask;
      cv::resize(part(local), full_mask, full_box.size(), 0, 0, cv::INTER_LINEAR);
      full_mask = full_mask > 127;
      std::optional<Instance> inst = TightInstance(full_mask, full_box.tl(), min_area_px);
      if (!inst) continue;
      inst->score =
          static_cast<float>(std::clamp(0.5 * fill + 0.5 * std::min(1.0, sphere), 0.0, 1.0));
      out.push_back(std::move(*inst));
    }
  }
  return out;
}

}  // namespace

absl::StatusOr<std::vector<Instance>> BuiltinSegmenter::Segment(const cv::Mat& bgr) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("the builtin backend needs a CV_8UC3 BGR image");
  }
  std::vector<Instance> out = FindFruit(bgr, options_, min_area_px_);
  for (size_t i = 0; i < out.size(); ++i) out[i].label = static_cast<int>(i) + 1;
  return out;
}

}  // namespace orchard::segmentation
