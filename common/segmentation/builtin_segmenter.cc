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

struct Candidate {
  Instance instance;
  cv::Point2f centre;  // the disc's, working pixels
  float radius = 0.0f;
};

// Small discs next to a much larger one are pieces of it seen between leaves; so are small
// discs in an image whose fruit are mostly much larger (fruit in one image lie at similar
// depths, so ripe fruit leave no small discs but pieces).
std::vector<Instance> DropFragments(std::vector<Candidate> candidates, const BuiltinOptions& o,
                                    std::vector<Instance>* dropped) {
  double median_radius = 0.0;
  if (candidates.size() >= 5) {
    std::vector<float> radii;
    for (const Candidate& c : candidates) radii.push_back(c.radius);
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    median_radius = radii[radii.size() / 2];
  }
  std::vector<Instance> out;
  for (const Candidate& small : candidates) {
    bool fragment = false;
    if (small.radius < o.fragment_max_radius_px) {
      fragment =
          o.fragment_image_ratio > 0.0 && median_radius >= o.fragment_image_ratio * small.radius;
      for (size_t i = 0; i < candidates.size() && !fragment; ++i) {
        const Candidate& big = candidates[i];
        if (&big == &small || big.radius < o.fragment_size_ratio * small.radius) continue;
        const cv::Point2f d = small.centre - big.centre;
        fragment = std::hypot(d.x, d.y) <= o.fragment_reach * big.radius;
      }
    }
    if (!fragment) {
      out.push_back(small.instance);
    } else if (dropped) {
      dropped->push_back(small.instance);
    }
  }
  return out;
}

// One image's fruit-colour blobs at the working scale, split into discs and filtered by
// shape, colour and shading; kept discs become candidates at full size.
class FruitFinder {
 public:
  FruitFinder(const cv::Mat& bgr, const BuiltinOptions& o, int min_area_px)
      : o_(o),
        scale_(o.work_scale),
        min_area_px_(min_area_px),
        min_work_area_(std::max(4.0, min_area_px * o.work_scale * o.work_scale)),
        full_image_(0, 0, bgr.cols, bgr.rows),
        cross_(cv::getStructuringElement(cv::MORPH_CROSS, cv::Size(o.morph_size, o.morph_size))) {
    cv::Mat work = bgr;
    if (scale_ < 1.0) cv::resize(bgr, work, cv::Size(), scale_, scale_, cv::INTER_AREA);
    classes_ = FruitColourClasses(work, o, hsv_, green_high_);
    cv::cvtColor(work, value_, cv::COLOR_BGR2GRAY);
  }

  // Parts dropped by a cue are kept here with the cue's name (for evaluation only).
  void TraceRejects(std::vector<Instance>* rejected, std::vector<std::string>* reasons) {
    rejected_ = rejected;
    reasons_ = reasons;
  }

  std::vector<Candidate> Find() {
    cv::Mat fruit = classes_ > 0;
    cv::morphologyEx(fruit, fruit, cv::MORPH_OPEN, cross_);
    cv::morphologyEx(fruit, fruit, cv::MORPH_CLOSE, cross_);
    ForEachBlob(fruit, cv::Point(0, 0), /*core=*/false);
    return std::move(out_);
  }

 private:
  // Each connected blob of `mask` (whose top-left lies at `origin` in the working image).
  void ForEachBlob(const cv::Mat& mask, cv::Point origin, bool core) {
    cv::Mat labels, stats, centroids;
    const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
    for (int c = 1; c < count; ++c) {
      if (stats.at<int>(c, cv::CC_STAT_AREA) < min_work_area_) continue;
      const cv::Rect box(stats.at<int>(c, cv::CC_STAT_LEFT), stats.at<int>(c, cv::CC_STAT_TOP),
                         stats.at<int>(c, cv::CC_STAT_WIDTH), stats.at<int>(c, cv::CC_STAT_HEIGHT));
      Blob(FillHoles(labels(box) == c), box + origin, core);
    }
  }

  void Blob(const cv::Mat& blob, const cv::Rect& box, bool core) {
    cv::Mat parts;
    std::vector<Disc> discs = SplitIntoDiscs(blob, o_.min_radius_px, o_.peak_merge_ratio, parts);
    // Small peaks at the rim of a large fruit would claim slivers of it: split again without.
    float largest = 0.0f, smallest = 1e9f;
    for (const Disc& d : discs) {
      largest = std::max(largest, d.radius);
      smallest = std::min(smallest, d.radius);
    }
    if (smallest < o_.fragment_max_radius_px &&
        largest >= o_.fragment_size_ratio * o_.fragment_max_radius_px) {
      discs = SplitIntoDiscs(blob, o_.fragment_max_radius_px, o_.peak_merge_ratio, parts);
    }
    for (size_t d = 0; d < discs.size(); ++d) {
      TryPart(parts == static_cast<int>(d) + 1, box, discs[d], core, /*trimmed=*/false);
    }
  }

  // The shape, colour and shading cues of one disc part; the part is kept or dropped.
  void TryPart(const cv::Mat& part, const cv::Rect& box, const Disc& disc, bool core,
               bool trimmed) {
    const int area = cv::countNonZero(part);
    if (area < min_work_area_) {
      Reject(part, box, "small");
      return;
    }
    const double r = disc.radius;
    if (area > o_.max_area_to_disc * M_PI * r * r) {
      if (!trimmed && Trim(part, box, disc, core)) return;
      Reject(part, box, "area");
      return;
    }
    std::vector<cv::Point> points;
    cv::findNonZero(part, points);
    cv::Point2f centre;
    float enclosing = 0.0f;
    cv::minEnclosingCircle(points, centre, enclosing);
    const double fill = area / (M_PI * std::max(0.5f, enclosing) * std::max(0.5f, enclosing));
    if (fill < o_.min_circle_fill) {
      if (!trimmed && Trim(part, box, disc, core)) return;
      Reject(part, box, "fill");
      return;
    }
    const Shading shading = MeasureShading(value_(box), part);
    const double sphere = std::max(shading.spread, shading.specular);
    double red = 0.0, hue = 0.0;
    for (const cv::Point& p : points) {
      red += classes_.at<uint8_t>(p + box.tl()) == 1;
      const int h = hsv_.at<cv::Vec3b>(p + box.tl())[0];
      hue += h >= o_.red_hue_low ? h - 180 : h;
    }
    red /= points.size();
    hue /= points.size();
    const bool round = fill >= o_.round_min_fill && sphere >= o_.round_min_shading && !trimmed;
    const int hue_margin = round ? o_.round_mean_hue_margin : o_.max_mean_hue_margin;
    if (hue > green_high_ + hue_margin) {
      Reject(part, box, core ? "hue (core)" : "hue");
      if (!core && o_.core_retry) RetryCore(part, box);
      return;
    }
    const double colour = std::max(red, 1.0 - red);
    if (sphere < o_.min_shading && colour < o_.strong_colour) {
      Reject(part, box, "shading");
      return;
    }
    Keep(part, box, disc, fill, sphere);
  }

  // A part that fails the shape tests may be a fruit with a strip of leaf or shadow attached:
  // opened with a disc of trim_radius_fraction x its own radius, the piece holding its centre
  // is tried once more. False when there is nothing to try.
  bool Trim(const cv::Mat& part, const cv::Rect& box, const Disc& disc, bool core) {
    if (o_.trim_radius_fraction <= 0.0) return false;
    const int k = static_cast<int>(std::lround(o_.trim_radius_fraction * disc.radius));
    if (k < 1) return false;
    cv::Mat opened;
    cv::morphologyEx(part, opened, cv::MORPH_OPEN,
                     cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * k + 1, 2 * k + 1)));
    cv::Mat labels;
    cv::connectedComponents(opened, labels, 8, CV_32S);
    const cv::Point c = disc.center;
    if (!cv::Rect(0, 0, labels.cols, labels.rows).contains(c)) return false;
    const int label = labels.at<int>(c);
    if (label == 0) return false;
    TryPart(labels == label, box, disc, core, /*trimmed=*/true);
    return true;
  }

  // A part too green on average may be a fruit grown together with leaf pixels at the band's
  // edge: its pixels at most at the mean-hue limit, opened again, are tried once more.
  void RetryCore(const cv::Mat& part, const cv::Rect& box) {
    const int limit = green_high_ + o_.max_mean_hue_margin;
    cv::Mat core = cv::Mat::zeros(part.size(), CV_8UC1);
    for (int y = 0; y < part.rows; ++y) {
      const auto* m = part.ptr<uint8_t>(y);
      const auto* h = hsv_.ptr<cv::Vec3b>(box.y + y) + box.x;
      const auto* c = classes_.ptr<uint8_t>(box.y + y) + box.x;
      auto* out = core.ptr<uint8_t>(y);
      for (int x = 0; x < part.cols; ++x) {
        out[x] = m[x] && (c[x] == 1 || h[x][0] <= limit) ? 255 : 0;
      }
    }
    cv::morphologyEx(core, core, cv::MORPH_OPEN, cross_);
    ForEachBlob(core, box.tl(), /*core=*/true);
  }

  void Reject(const cv::Mat& part, const cv::Rect& box, const char* reason) {
    if (!rejected_) return;
    std::optional<Instance> inst = FullSize(part, box);
    if (!inst) return;
    rejected_->push_back(std::move(*inst));
    reasons_->push_back(reason);
  }

  void Keep(const cv::Mat& part, const cv::Rect& box, const Disc& disc, double fill,
            double sphere) {
    std::optional<Instance> inst = FullSize(part, box);
    if (!inst) return;
    inst->score =
        static_cast<float>(std::clamp(0.5 * fill + 0.5 * std::min(1.0, sphere), 0.0, 1.0));
    out_.push_back(
        {std::move(*inst), cv::Point2f(disc.center) + cv::Point2f(box.tl()), disc.radius});
  }

  // Back to full size: the part's box scaled up, its mask resampled.
  std::optional<Instance> FullSize(const cv::Mat& part, const cv::Rect& box) const {
    const double s = scale_;
    const cv::Rect local = cv::boundingRect(part);
    const cv::Rect work_box = local + box.tl();
    const cv::Rect full_box =
        cv::Rect(cv::Point(static_cast<int>(std::floor(work_box.x / s)),
                           static_cast<int>(std::floor(work_box.y / s))),
                 cv::Point(static_cast<int>(std::ceil(work_box.br().x / s)),
                           static_cast<int>(std::ceil(work_box.br().y / s)))) &
        full_image_;
    if (full_box.empty()) return std::nullopt;
    cv::Mat full_mask;
    cv::resize(part(local), full_mask, full_box.size(), 0, 0, cv::INTER_LINEAR);
    full_mask = full_mask > 127;
    return TightInstance(full_mask, full_box.tl(), min_area_px_);
  }

  const BuiltinOptions& o_;
  const double scale_;
  const int min_area_px_;
  const double min_work_area_;
  const cv::Rect full_image_;
  const cv::Mat cross_;
  cv::Mat hsv_, classes_, value_;
  int green_high_ = 0;
  std::vector<Candidate> out_;
  std::vector<Instance>* rejected_ = nullptr;
  std::vector<std::string>* reasons_ = nullptr;
};

}  // namespace

absl::StatusOr<std::vector<Instance>> BuiltinSegmenter::Segment(const cv::Mat& bgr) const {
  return SegmentTraced(bgr, nullptr, nullptr);
}

absl::StatusOr<std::vector<Instance>> BuiltinSegmenter::SegmentTraced(
    const cv::Mat& bgr, std::vector<Instance>* rejected, std::vector<std::string>* reasons) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    return absl::InvalidArgumentError("the builtin backend needs a CV_8UC3 BGR image");
  }
  if ((rejected == nullptr) != (reasons == nullptr)) {
    return absl::InvalidArgumentError("SegmentTraced needs both or neither of its outputs");
  }
  FruitFinder finder(bgr, options_, min_area_px_);
  finder.TraceRejects(rejected, reasons);
  std::vector<Instance> fragments;
  std::vector<Instance> out =
      DropFragments(finder.Find(), options_, rejected ? &fragments : nullptr);
  for (Instance& f : fragments) {
    rejected->push_back(std::move(f));
    reasons->push_back("fragment");
  }
  for (size_t i = 0; i < out.size(); ++i) out[i].label = static_cast<int>(i) + 1;
  return out;
}

}  // namespace orchard::segmentation
