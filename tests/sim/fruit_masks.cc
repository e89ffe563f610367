#include "fruit_masks.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "random.h"

namespace orchard::sim {
namespace {

int Find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

cv::Rect ViewBox(const FruitView& view, const cv::Size& size, int margin) {
  const double r = std::sqrt(std::max(view.full_px, view.visible_px) / M_PI) * 1.3 + margin + 2;
  const cv::Rect box(static_cast<int>(std::floor(view.center_px.x() - r)),
                     static_cast<int>(std::floor(view.center_px.y() - r)),
                     static_cast<int>(std::ceil(2 * r)) + 1,
                     static_cast<int>(std::ceil(2 * r)) + 1);
  return box & cv::Rect(0, 0, size.width, size.height);
}

void Paint(const cv::Mat& mask, const cv::Rect& box, uint16_t label, cv::Mat& labels) {
  for (int y = 0; y < box.height; ++y) {
    const auto* m = mask.ptr<uint8_t>(y);
    auto* out = labels.ptr<uint16_t>(box.y + y) + box.x;
    for (int x = 0; x < box.width; ++x) {
      if (m[x] != 0 && out[x] == 0) out[x] = label;
    }
  }
}

cv::Mat Disk(int radius) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * radius + 1, 2 * radius + 1));
}

}  // namespace

FruitMasks MakeFruitMasks(const CameraFrame& frame, const OrchardModel& model,
                          const SimKnobs& knobs, double typical_radius_px, uint64_t key) {
  FruitMasks out;
  const cv::Size size = frame.fruit_labels.size();
  out.labels = cv::Mat::zeros(size, CV_16U);
  std::vector<const FruitView*> detected;
  for (const FruitView& view : frame.views) {
    if (view.visible_px < knobs.mask_min_area_px) continue;
    if (HashUniform(HashKey(key, 1, static_cast<uint64_t>(view.fruit))) < knobs.mask_miss_rate) {
      ++out.missed;
      continue;
    }
    detected.push_back(&view);
  }
  std::vector<int> parent(detected.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (size_t i = 0; i < detected.size(); ++i) {
    const int ci = model.fruits[detected[i]->fruit].cluster;
    if (ci < 0) continue;
    for (size_t j = i + 1; j < detected.size(); ++j) {
      if (model.fruits[detected[j]->fruit].cluster != ci) continue;
      const uint64_t pair_key = HashKey(key, 2, static_cast<uint64_t>(detected[i]->fruit),
                                        static_cast<uint64_t>(detected[j]->fruit));
      if (HashUniform(pair_key) < knobs.mask_merge_rate && Find(parent, i) != Find(parent, j)) {
        parent[Find(parent, j)] = Find(parent, i);
        ++out.merged;
      }
    }
  }
  std::vector<int> group_label(detected.size(), 0);
  uint16_t next = 1;
  for (size_t i = 0; i < detected.size(); ++i) {
    const int root = Find(parent, i);
    if (group_label[root] == 0) group_label[root] = next++;
    group_label[i] = group_label[root];
  }
  out.label_truth.resize(next - 1);
  for (size_t i = 0; i < detected.size(); ++i) {
    FruitMasks::LabelTruth& truth = out.label_truth[group_label[i] - 1];
    if (truth.fruits.empty()) truth.depth_m = detected[i]->depth_m;
    truth.fruits.push_back(detected[i]->fruit);
    truth.visible_px += detected[i]->visible_px;
    truth.full_px += detected[i]->full_px;
  }
  // Each detection: its visible pixels, grown (leakage) or shrunk (noise) at the boundary.
  for (size_t i = 0; i < detected.size(); ++i) {
    const FruitView& view = *detected[i];
    const uint64_t k = HashKey(key, 3, static_cast<uint64_t>(view.fruit));
    const int leak = static_cast<int>(std::lround(HashUniform(k) * knobs.mask_leakage_px));
    const int erode = static_cast<int>(std::lround(HashUniform(k + 1) * knobs.mask_noise_px));
    const cv::Rect box = ViewBox(view, size, leak + 1);
    if (box.empty()) continue;
    cv::Mat mask(box.size(), CV_8U);
    for (int y = 0; y < box.height; ++y) {
      const auto* labels = frame.fruit_labels.ptr<int32_t>(box.y + y) + box.x;
      auto* m = mask.ptr<uint8_t>(y);
      for (int x = 0; x < box.width; ++x) m[x] = labels[x] == view.fruit ? 255 : 0;
    }
    if (erode > 0 && view.visible_px > 4 * knobs.mask_min_area_px) {
      cv::erode(mask, mask, Disk(erode));
    }
    if (leak > 0) cv::dilate(mask, mask, Disk(leak));
    Paint(mask, box, static_cast<uint16_t>(group_label[i]), out.labels);
  }
  out.detections = next - 1;
  // False positives: fruit-sized blobs on leaves.
  const int count = static_cast<int>(detected.size());
  for (int i = 0; i < count; ++i) {
    const uint64_t k = HashKey(key, 4, static_cast<uint64_t>(i));
    if (HashUniform(k) >= knobs.mask_false_positive_rate) continue;
    for (int attempt = 0; attempt < 30; ++attempt) {
      const int x = static_cast<int>(HashUniform(k + 10 + 2 * attempt) * size.width);
      const int y = static_cast<int>(HashUniform(k + 11 + 2 * attempt) * size.height);
      if (frame.materials.at<uint8_t>(y, x) != static_cast<uint8_t>(Material::kLeaf) ||
          out.labels.at<uint16_t>(y, x) != 0) {
        continue;
      }
      const double r = std::max(2.0, typical_radius_px * (0.6 + 0.8 * HashUniform(k + 1)));
      cv::Mat blob = cv::Mat::zeros(size, CV_8U);
      cv::ellipse(
          blob, cv::Point(x, y),
          cv::Size(static_cast<int>(r), static_cast<int>(r * (0.7 + 0.5 * HashUniform(k + 2)))),
          360.0 * HashUniform(k + 3), 0, 360, cv::Scalar(255), cv::FILLED);
      Paint(blob, cv::Rect(0, 0, size.width, size.height), next++, out.labels);
      out.label_truth.emplace_back();
      ++out.false_positives;
      break;
    }
  }
  out.detections = next - 1;
  return out;
}

}  // namespace orchard::sim
