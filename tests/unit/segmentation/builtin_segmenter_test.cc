#include "segmentation/builtin_segmenter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>

namespace orchard::segmentation {
namespace {

// A canopy of overlapping flat leaf ellipses in leaf greens, with pixel noise (BGR).
cv::Mat Leaves(cv::Size size, unsigned seed) {
  static const cv::Vec3b kGreens[] = {
      {66, 138, 89}, {77, 153, 110}, {59, 120, 77}, {84, 161, 125}, {89, 148, 97}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  cv::Mat image(size, CV_8UC3, cv::Scalar(40, 70, 45));
  for (int i = 0; i < size.area() / 150; ++i) {
    const cv::Point centre(static_cast<int>(u(rng) * size.width),
                           static_cast<int>(u(rng) * size.height));
    const cv::Size axes(static_cast<int>(8 + 10 * u(rng)), static_cast<int>(4 + 8 * u(rng)));
    const double brightness = 0.6 + 0.6 * u(rng);
    const cv::Vec3b g = kGreens[static_cast<int>(u(rng) * 5) % 5];
    cv::ellipse(image, centre, axes, 180 * u(rng), 0, 360,
                cv::Scalar(std::min(255.0, g[0] * brightness), std::min(255.0, g[1] * brightness),
                           std::min(255.0, g[2] * brightness)),
                cv::FILLED);
  }
  cv::Mat noise(size, CV_8UC3);
  cv::RNG(seed).fill(noise, cv::RNG::NORMAL, cv::Scalar::all(0), cv::Scalar::all(4));
  cv::Mat noisy;
  cv::add(image, noise, noisy, cv::noArray(), CV_8UC3);
  return noisy;
}

// A sphere of colour `bgr` lit from the upper left, with a specular highlight.
void DrawFruit(cv::Mat& image, cv::Point centre, int radius, cv::Vec3d bgr) {
  for (int y = -radius; y <= radius; ++y) {
    for (int x = -radius; x <= radius; ++x) {
      const double r2 = (x * x + y * y) / static_cast<double>(radius * radius);
      if (r2 > 1.0) continue;
      const double nz = std::sqrt(1.0 - r2);
      const double lambert = std::max(0.0, (-0.5 * x / radius - 0.5 * y / radius + 0.7 * nz));
      const double shade = 0.45 + 0.65 * lambert;
      const cv::Point p = centre + cv::Point(x, y);
      if (!cv::Rect(0, 0, image.cols, image.rows).contains(p)) continue;
      cv::Vec3b& px = image.at<cv::Vec3b>(p);
      for (int c = 0; c < 3; ++c) px[c] = cv::saturate_cast<uint8_t>(bgr[c] * shade);
    }
  }
  cv::circle(image, centre + cv::Point(-radius / 3, -radius / 3), std::max(1, radius / 6),
             cv::Scalar(235, 240, 240), cv::FILLED);
}

double IoU(const Instance& inst, cv::Point centre, int radius, cv::Size size) {
  cv::Mat truth = cv::Mat::zeros(size, CV_8UC1);
  cv::circle(truth, centre, radius, cv::Scalar(255), cv::FILLED);
  cv::Mat found = cv::Mat::zeros(size, CV_8UC1);
  inst.mask.copyTo(found(inst.box));
  return cv::countNonZero(truth & found) / static_cast<double>(cv::countNonZero(truth | found));
}

const Instance* Best(const std::vector<Instance>& found, cv::Point centre, int radius,
                     cv::Size size, double& iou) {
  const Instance* best = nullptr;
  iou = 0.0;
  for (const Instance& inst : found) {
    const double v = IoU(inst, centre, radius, size);
    if (v > iou) {
      iou = v;
      best = &inst;
    }
  }
  return best;
}

BuiltinSegmenter Segmenter() { return BuiltinSegmenter(BuiltinOptions(), 12); }

// Segments `image` and checks the instance count and whether the disc at `centre` is one of
// the instances (IoU >= 0.5) or is not (IoU < 0.3).
void ExpectDisc(const BuiltinOptions& options, const cv::Mat& image, cv::Point centre, int radius,
                bool present, size_t count) {
  absl::StatusOr<std::vector<Instance>> found = BuiltinSegmenter(options, 12).Segment(image);
  ASSERT_TRUE(found.ok()) << found.status();
  double iou = 0.0;
  Best(*found, centre, radius, image.size(), iou);
  if (present) {
    EXPECT_GE(iou, 0.5) << centre;
  } else {
    EXPECT_LT(iou, 0.3) << centre;
  }
  EXPECT_EQ(found->size(), count);
}

TEST(BuiltinSegmenter, FindsRedAndYellowGreenFruitOnLeaves) {
  cv::Mat image = Leaves(cv::Size(400, 300), 1);
  const cv::Point red(100, 150), green(280, 120);
  DrawFruit(image, red, 18, cv::Vec3d(40, 35, 190));     // BGR: a red apple
  DrawFruit(image, green, 16, cv::Vec3d(70, 190, 170));  // a yellow-green apple
  absl::StatusOr<std::vector<Instance>> found = Segmenter().Segment(image);
  ASSERT_TRUE(found.ok()) << found.status();
  double iou = 0.0;
  ASSERT_NE(Best(*found, red, 18, image.size(), iou), nullptr);
  EXPECT_GE(iou, 0.7);
  ASSERT_NE(Best(*found, green, 16, image.size(), iou), nullptr);
  EXPECT_GE(iou, 0.7);
  EXPECT_EQ(found->size(), 2u);
  for (const Instance& inst : *found) {
    EXPECT_EQ(inst.mask.size(), inst.box.size());
    EXPECT_EQ(cv::countNonZero(inst.mask), inst.area_px);
    EXPECT_GT(inst.score, 0.0f);
    EXPECT_LE(inst.score, 1.0f);
  }
}

TEST(BuiltinSegmenter, FindsSmallGreenFruitAtFullScale) {
  cv::Mat image = Leaves(cv::Size(300, 200), 6);
  constexpr int kRadius = 5;  // a 2.5 cm fruit at 1.5 m in the simulator's camera
  const std::vector<cv::Point> centres = {{60, 50}, {150, 120}, {240, 70}};
  for (const cv::Point& c : centres) DrawFruit(image, c, kRadius, cv::Vec3d(70, 190, 170));
  absl::StatusOr<std::vector<Instance>> found = Segmenter().Segment(image);
  ASSERT_TRUE(found.ok()) << found.status();
  for (const cv::Point& c : centres) {
    double iou = 0.0;
    EXPECT_NE(Best(*found, c, kRadius, image.size(), iou), nullptr) << c;
    EXPECT_GE(iou, 0.5) << c;
  }
  // At half scale its radius is 2.5 px and some are lost: the reason for
  // the default.
  BuiltinOptions half;
  half.work_scale = 0.5;
  found = BuiltinSegmenter(half, 12).Segment(image);
  ASSERT_TRUE(found.ok());
  int matched = 0;
  for (const cv::Point& c : centres) {
    double iou = 0.0;
    Best(*found, c, kRadius, image.size(), iou);
    matched += iou >= 0.5;
  }
  EXPECT_LT(matched, static_cast<int>(centres.size()));
}

TEST(BuiltinSegmenter, PlainLeavesGiveNothing) {
  for (unsigned seed : {2u, 3u, 4u}) {
    absl::StatusOr<std::vector<Instance>> found =
        Segmenter().Segment(Leaves(cv::Size(400, 300), seed));
    ASSERT_TRUE(found.ok());
    EXPECT_TRUE(found->empty()) << "seed " << seed << ": " << found->size() << " instances";
  }
}

TEST(BuiltinSegmenter, SplitsTwoTouchingFruits) {
  cv::Mat image = Leaves(cv::Size(300, 200), 5);
  DrawFruit(image, cv::Point(120, 100), 20, cv::Vec3d(40, 35, 190));
  DrawFruit(image, cv::Point(157, 104), 19, cv::Vec3d(45, 40, 180));
  absl::StatusOr<std::vector<Instance>> found = Segmenter().Segment(image);
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 2u);
  double iou = 0.0;
  EXPECT_NE(Best(*found, cv::Point(120, 100), 20, image.size(), iou), nullptr);
  EXPECT_GE(iou, 0.6);
  EXPECT_NE(Best(*found, cv::Point(157, 104), 19, image.size(), iou), nullptr);
  EXPECT_GE(iou, 0.6);
}

TEST(BuiltinSegmenter, DropsAPieceBesideABiggerFruitButKeepsALoneSmallOne) {
  cv::Mat image = Leaves(cv::Size(400, 300), 7);
  const cv::Point big(120, 150), piece(146, 150), lone(320, 80);
  DrawFruit(image, big, 15, cv::Vec3d(40, 35, 190));
  // A leaf across the fruit's right side leaves a small piece of it showing.
  cv::rectangle(image, cv::Rect(133, 120, 7, 60), cv::Scalar(66, 138, 89), cv::FILLED);
  DrawFruit(image, piece, 4, cv::Vec3d(40, 35, 190));
  DrawFruit(image, lone, 4, cv::Vec3d(40, 35, 190));
  BuiltinOptions options;
  options.fragment_max_radius_px = 6.0;
  ExpectDisc(options, image, lone, 4, true, 2);
  ExpectDisc(options, image, piece, 4, false, 2);
  options.fragment_max_radius_px = 0.0;  // disabled: the piece is an instance of its own
  ExpectDisc(options, image, piece, 4, true, 3);
}

TEST(BuiltinSegmenter, ASmallDiscAmongLargeFruitIsAPiece) {
  cv::Mat image = Leaves(cv::Size(500, 300), 9);
  for (int i = 0; i < 6; ++i) {
    DrawFruit(image, cv::Point(50 + 80 * i, 80), 12, cv::Vec3d(40, 35, 190));
  }
  const cv::Point small(250, 230);  // far from every large fruit
  DrawFruit(image, small, 4, cv::Vec3d(40, 35, 190));
  BuiltinOptions options;
  options.fragment_max_radius_px = 5.0;
  ExpectDisc(options, image, small, 4, false, 6);
  options.fragment_image_ratio = 0.0;
  ExpectDisc(options, image, small, 4, true, 7);
}

TEST(BuiltinSegmenter, APeakAtTheEndOfALargeFruitsSpurIsNoFruit) {
  // Fruit colour running out of a large fruit (a stem, a blushed leaf) ends in a small peak.
  cv::Mat image = Leaves(cv::Size(300, 200), 10);
  const cv::Point centre(150, 100);
  DrawFruit(image, centre, 12, cv::Vec3d(40, 35, 190));
  cv::rectangle(image, cv::Rect(160, 98, 26, 5), cv::Scalar(40, 35, 170), cv::FILLED);
  DrawFruit(image, cv::Point(190, 100), 4, cv::Vec3d(40, 35, 190));
  BuiltinOptions options;
  options.fragment_max_radius_px = 6.0;
  options.fragment_reach = 0.0;  // only the split decides here
  absl::StatusOr<std::vector<Instance>> found = BuiltinSegmenter(options, 12).Segment(image);
  ASSERT_TRUE(found.ok());
  ASSERT_EQ(found->size(), 1u);
  double iou = 0.0;
  EXPECT_NE(Best(*found, centre, 12, image.size(), iou), nullptr);
  EXPECT_GE(iou, 0.6);

  options.fragment_max_radius_px = 0.0;  // the spur's peaks become discs of their own
  found = BuiltinSegmenter(options, 12).Segment(image);
  ASSERT_TRUE(found.ok());
  EXPECT_GT(found->size(), 1u);
}

TEST(BuiltinSegmenter, AShadedRoundFruitMayBeGreenerThanTheBand) {
  // Hue 42 (OpenCV scale): inside the band of this canopy (its leaves' hue ~50 shifts the band's
  // end to 43), but above the mean-hue limit for flat blobs (43 - 2).
  cv::Mat image = Leaves(cv::Size(300, 200), 8);
  const cv::Point centre(150, 100);
  DrawFruit(image, centre, 14, cv::Vec3d(70, 190, 142));
  absl::StatusOr<std::vector<Instance>> found = Segmenter().Segment(image);
  ASSERT_TRUE(found.ok());
  double iou = 0.0;
  EXPECT_NE(Best(*found, centre, 14, image.size(), iou), nullptr);
  EXPECT_GE(iou, 0.6);

  BuiltinOptions strict;
  strict.round_mean_hue_margin = strict.max_mean_hue_margin;
  found = BuiltinSegmenter(strict, 12).Segment(image);
  ASSERT_TRUE(found.ok());
  Best(*found, centre, 14, image.size(), iou);
  EXPECT_LT(iou, 0.3);
}

// A red fruit with thin strips of fruit colour running out of it (leaf veins or shadow at the
// band's edge): the part is too ragged for the circle-fill test.
cv::Mat FruitWithStrips(cv::Point centre, int radius) {
  cv::Mat image = Leaves(cv::Size(300, 200), 12);
  DrawFruit(image, centre, radius, cv::Vec3d(40, 35, 190));
  const cv::Scalar red(40, 35, 170);
  cv::line(image, centre, centre + cv::Point(24, 2), red, 4);
  cv::line(image, centre, centre + cv::Point(-3, -24), red, 4);
  cv::line(image, centre, centre + cv::Point(-17, 17), red, 4);
  return image;
}

TEST(BuiltinSegmenter, TracedSegmentationNamesTheCueThatDroppedAPart) {
  const cv::Point centre(150, 100);
  const cv::Mat image = FruitWithStrips(centre, 12);
  const BuiltinSegmenter segmenter = Segmenter();
  std::vector<Instance> rejected;
  std::vector<std::string> reasons;
  absl::StatusOr<std::vector<Instance>> traced =
      segmenter.SegmentTraced(image, &rejected, &reasons);
  ASSERT_TRUE(traced.ok()) << traced.status();
  absl::StatusOr<std::vector<Instance>> plain = segmenter.Segment(image);
  ASSERT_TRUE(plain.ok());
  ASSERT_EQ(traced->size(), plain->size());
  for (size_t i = 0; i < plain->size(); ++i) EXPECT_EQ((*traced)[i].box, (*plain)[i].box);

  double iou = 0.0;
  Best(*traced, centre, 12, image.size(), iou);
  EXPECT_LT(iou, 0.3);
  ASSERT_EQ(rejected.size(), reasons.size());
  const Instance* dropped = Best(rejected, centre, 12, image.size(), iou);
  ASSERT_NE(dropped, nullptr);
  EXPECT_GE(iou, 0.4);
  EXPECT_EQ(reasons[dropped - rejected.data()], "fill");

  EXPECT_EQ(segmenter.SegmentTraced(image, &rejected, nullptr).status().code(),
            absl::StatusCode::kInvalidArgument);
}

TEST(BuiltinSegmenter, TrimmingCutsStripsOffARaggedFruit) {
  const cv::Point centre(150, 100);
  const cv::Mat image = FruitWithStrips(centre, 12);
  BuiltinOptions options;
  options.trim_radius_fraction = 0.6;
  ExpectDisc(options, image, centre, 12, /*present=*/true, 1);
  options.trim_radius_fraction = 0.0;
  ExpectDisc(options, image, centre, 12, /*present=*/false, 0);
  options.trim_radius_fraction = 1.5;
  EXPECT_FALSE(options.Validate().ok());
}

TEST(BuiltinSegmenter, RejectsNonColourImages) {
  EXPECT_EQ(Segmenter().Segment(cv::Mat::zeros(10, 10, CV_8UC1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  absl::StatusOr<std::vector<Instance>> empty =
      Segmenter().Segment(cv::Mat::zeros(50, 50, CV_8UC3));
  ASSERT_TRUE(empty.ok());
  EXPECT_TRUE(empty->empty());
}

}  // namespace
}  // namespace orchard::segmentation
