#include "segmentation/disc_split.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <opencv2/imgproc.hpp>

namespace orchard::segmentation {

std::vector<Disc> SplitIntoDiscs(const cv::Mat& blob, double min_radius, double merge_ratio,
                                 cv::Mat& parts) {
  cv::Mat padded;
  cv::copyMakeBorder(blob, padded, 1, 1, 1, 1, cv::BORDER_CONSTANT, 0);
  cv::Mat dist;
  cv::distanceTransform(padded, dist, cv::DIST_L2, cv::DIST_MASK_5);
  dist = dist(cv::Rect(1, 1, blob.cols, blob.rows));
  cv::Mat dilated;
  cv::dilate(dist, dilated, cv::Mat());

  std::vector<Disc> candidates;
  for (int y = 0; y < dist.rows; ++y) {
    const auto* d = dist.ptr<float>(y);
    const auto* m = dilated.ptr<float>(y);
    for (int x = 0; x < dist.cols; ++x) {
      if (d[x] >= min_radius && d[x] >= m[x]) candidates.push_back({cv::Point(x, y), d[x]});
    }
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Disc& a, const Disc& b) { return a.radius > b.radius; });
  std::vector<Disc> discs;
  for (const Disc& c : candidates) {
    bool merged = false;
    for (const Disc& k : discs) {
      const double dx = c.center.x - k.center.x, dy = c.center.y - k.center.y;
      if (std::sqrt(dx * dx + dy * dy) < merge_ratio * k.radius) {
        merged = true;
        break;
      }
    }
    if (!merged) discs.push_back(c);
  }

  parts = cv::Mat::zeros(blob.size(), CV_32S);
  if (discs.empty()) return discs;
  // Each disc claims the pixels within twice its radius where it is deepest.
  cv::Mat depth(blob.size(), CV_32F, cv::Scalar(-1e9f));
  const cv::Rect all(0, 0, blob.cols, blob.rows);
  for (size_t i = 0; i < discs.size(); ++i) {
    const int reach = static_cast<int>(std::ceil(2.0f * discs[i].radius)) + 1;
    const cv::Point c = discs[i].center;
    const cv::Rect area = cv::Rect(c.x - reach, c.y - reach, 2 * reach + 1, 2 * reach + 1) & all;
    for (int y = area.y; y < area.br().y; ++y) {
      const auto* b = blob.ptr<uint8_t>(y);
      auto* d = depth.ptr<float>(y);
      auto* p = parts.ptr<int32_t>(y);
      for (int x = area.x; x < area.br().x; ++x) {
        if (!b[x]) continue;
        const float dx = static_cast<float>(x - c.x), dy = static_cast<float>(y - c.y);
        const float v = discs[i].radius - std::sqrt(dx * dx + dy * dy);
        if (v > d[x]) {
          d[x] = v;
          p[x] = static_cast<int32_t>(i) + 1;
        }
      }
    }
  }
  return discs;
}

}  // namespace orchard::segmentation
