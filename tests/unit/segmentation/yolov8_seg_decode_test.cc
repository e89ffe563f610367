#include "segmentation/yolov8_seg_decode.h"

#include <gtest/gtest.h>

namespace orchard::segmentation {
namespace {

constexpr int kClasses = 2;
constexpr int kCoeffs = 2;
constexpr int kChannels = 4 + kClasses + kCoeffs;

struct Anchor {
  float cx, cy, w, h;
  int cls;
  float score;
  float c0, c1;
};

cv::Mat Head(const std::vector<Anchor>& anchors) {
  const int sizes[] = {1, kChannels, static_cast<int>(anchors.size())};
  cv::Mat out(3, sizes, CV_32F, cv::Scalar(0));
  cv::Mat view(kChannels, static_cast<int>(anchors.size()), CV_32F, out.ptr());
  for (size_t n = 0; n < anchors.size(); ++n) {
    const Anchor& a = anchors[n];
    const int i = static_cast<int>(n);
    view.at<float>(0, i) = a.cx;
    view.at<float>(1, i) = a.cy;
    view.at<float>(2, i) = a.w;
    view.at<float>(3, i) = a.h;
    view.at<float>(4 + a.cls, i) = a.score;
    view.at<float>(4 + kClasses, i) = a.c0;
    view.at<float>(5 + kClasses, i) = a.c1;
  }
  return out;
}

// 4x4 prototypes over a 16x16 input: channel 0 is +10 in proto columns 0-1 and -10 in 2-3
// (the left half of the input), channel 1 is +10 everywhere.
cv::Mat Protos() {
  const int sizes[] = {1, kCoeffs, 4, 4};
  cv::Mat out(4, sizes, CV_32F);
  float* p = out.ptr<float>();
  for (int y = 0; y < 4; ++y) {
    for (int x = 0; x < 4; ++x) {
      p[y * 4 + x] = x < 2 ? 10.0f : -10.0f;
      p[16 + y * 4 + x] = 10.0f;
    }
  }
  return out;
}

// A 32x16 image in a 16x16 input: scale 0.5, 4 rows of padding above and below.
const std::vector<Anchor> kAnchors = {
    {8, 8, 16, 8, 0, 0.9f, 1, 0},     // the whole image, mask = its left half
    {8.5f, 8, 16, 8, 0, 0.6f, 1, 0},  // nearly the same box: NMS drops it
    {12, 8, 4, 4, 1, 0.7f, 0, 1},     // a small box of class 1, mask = the whole box
    {4, 4, 4, 4, 0, 0.2f, 1, 0},      // below the score threshold
};

TEST(Letterbox, ScaleAndPadding) {
  const Letterbox small = ComputeLetterbox(cv::Size(32, 16), 16);
  EXPECT_DOUBLE_EQ(small.scale, 0.5);
  EXPECT_EQ(small.pad_x, 0);
  EXPECT_EQ(small.pad_y, 4);
  const Letterbox camera = ComputeLetterbox(cv::Size(1224, 1024), 640);
  EXPECT_NEAR(camera.scale, 640.0 / 1224, 1e-12);
  EXPECT_EQ(camera.pad_x, 0);
  EXPECT_EQ(camera.pad_y, 52);  // 1024 * 0.5229 = 535 rows
  const cv::Mat image(1024, 1224, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat boxed = LetterboxImage(image, camera);
  ASSERT_EQ(boxed.size(), cv::Size(640, 640));
  EXPECT_EQ(boxed.at<cv::Vec3b>(10, 300), cv::Vec3b(114, 114, 114));
  EXPECT_EQ(boxed.at<cv::Vec3b>(300, 300), cv::Vec3b(10, 20, 30));
  EXPECT_EQ(boxed.at<cv::Vec3b>(52 + 535 + 1, 300), cv::Vec3b(114, 114, 114));
}

TEST(DecodeYolov8Seg, NmsThresholdAndPrototypeMasks) {
  const Letterbox lb = ComputeLetterbox(cv::Size(32, 16), 16);
  absl::StatusOr<std::vector<Instance>> out =
      DecodeYolov8Seg(Head(kAnchors), Protos(), lb, OnnxOptions(), 1);
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->size(), 2u);
  const Instance& whole = (*out)[0];
  EXPECT_FLOAT_EQ(whole.score, 0.9f);
  EXPECT_EQ(whole.label, 1);
  // The left half of the input is the left 16 columns of the image, all 16 rows.
  EXPECT_EQ(whole.box, cv::Rect(0, 0, 16, 16));
  EXPECT_EQ(whole.area_px, 256);
  EXPECT_EQ(cv::countNonZero(whole.mask), 256);

  const Instance& small = (*out)[1];
  EXPECT_FLOAT_EQ(small.score, 0.7f);
  EXPECT_EQ(small.label, 2);
  EXPECT_EQ(small.box, cv::Rect(20, 4, 8, 8));  // input (10..14, 6..10) back through the letterbox
  EXPECT_EQ(small.area_px, 64);
}

TEST(DecodeYolov8Seg, FruitClassesAndNmsIou) {
  const Letterbox lb = ComputeLetterbox(cv::Size(32, 16), 16);
  OnnxOptions options;
  options.fruit_classes = {1};
  absl::StatusOr<std::vector<Instance>> out =
      DecodeYolov8Seg(Head(kAnchors), Protos(), lb, options, 1);
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->size(), 1u);
  EXPECT_EQ((*out)[0].box, cv::Rect(20, 4, 8, 8));

  options = OnnxOptions();
  options.nms_iou = 0.99f;
  out = DecodeYolov8Seg(Head(kAnchors), Protos(), lb, options, 1);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->size(), 3u);

  options = OnnxOptions();
  options.score_threshold = 0.15f;
  options.nms_iou = 0.99f;
  out = DecodeYolov8Seg(Head(kAnchors), Protos(), lb, options, 1);
  ASSERT_TRUE(out.ok());
  EXPECT_EQ(out->size(), 4u);
}

TEST(DecodeYolov8Seg, MaskThresholdAndMinimumArea) {
  const Letterbox lb = ComputeLetterbox(cv::Size(32, 16), 16);
  OnnxOptions options;
  options.mask_threshold = 0.99999f;  // logit 11.5: above every prototype value
  absl::StatusOr<std::vector<Instance>> out =
      DecodeYolov8Seg(Head(kAnchors), Protos(), lb, options, 1);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->empty());

  out = DecodeYolov8Seg(Head(kAnchors), Protos(), lb, OnnxOptions(), 100);
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->size(), 1u);  // the 64-pixel mask is below 100
  EXPECT_EQ((*out)[0].area_px, 256);
}

TEST(DecodeYolov8Seg, RejectsBadShapes) {
  const Letterbox lb = ComputeLetterbox(cv::Size(32, 16), 16);
  EXPECT_FALSE(DecodeYolov8Seg(cv::Mat::zeros(8, 4, CV_32F), Protos(), lb, OnnxOptions(), 1).ok());
  const int sizes[] = {1, 5, 4};  // 4 box values + 1 class, but 2 mask coefficients are needed
  EXPECT_FALSE(
      DecodeYolov8Seg(cv::Mat(3, sizes, CV_32F, cv::Scalar(0)), Protos(), lb, OnnxOptions(), 1)
          .ok());
}

}  // namespace
}  // namespace orchard::segmentation
