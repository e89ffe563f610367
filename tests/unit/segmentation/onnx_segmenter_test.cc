#include "segmentation/onnx_segmenter.h"

#include <gtest/gtest.h>

#include <fstream>

#include "segmentation/segmenter.h"

namespace orchard::segmentation {
namespace {

// The graph make_tiny_yolov8seg.py writes: a 64x64 input; anchor 0 (class 0, 0.9) covers input
// (16..32, 24..40) with mask = the white input cells; anchor 3 (class 1, 0.7) covers input
// (40..56, 24..40) with mask = the black cells; anchor 1 is an NMS duplicate of 0.
OnnxOptions TinyOptions() {
  OnnxOptions options;
  options.input_size = 64;
  return options;
}

// 128x64: the letterbox scales by 0.5 and pads 16 rows above; the white square at image
// (32..64, 16..48) is input (16..32, 24..40), exactly anchor 0's box.
cv::Mat TinyImage() {
  cv::Mat image = cv::Mat::zeros(64, 128, CV_8UC3);
  image(cv::Rect(32, 16, 32, 32)).setTo(cv::Scalar(255, 255, 255));
  return image;
}

TEST(OnnxSegmenter, RunsTheTinyModelEndToEnd) {
  absl::StatusOr<std::unique_ptr<OnnxSegmenter>> segmenter =
      OnnxSegmenter::Load(TINY_YOLOV8SEG_ONNX, TinyOptions(), 12);
  ASSERT_TRUE(segmenter.ok()) << segmenter.status();
  EXPECT_EQ((*segmenter)->Name(), "onnx");
  absl::StatusOr<std::vector<Instance>> out = (*segmenter)->Segment(TinyImage());
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->size(), 2u);
  EXPECT_NEAR((*out)[0].score, 0.9f, 1e-6);
  EXPECT_EQ((*out)[0].box, cv::Rect(32, 16, 32, 32));
  // Bilinear prototypes: at each corner of the square the logit is -10 + 20 wx wy, with
  // wx, wy = 0.5625, 0.6875, ... for the pixels from the corner, so 6 corner pixels per corner
  // (wx wy < 0.5) fall outside.
  EXPECT_EQ((*out)[0].area_px, 32 * 32 - 4 * 6);
  EXPECT_EQ((*out)[0].mask.at<uint8_t>(0, 0), 0);
  EXPECT_EQ((*out)[0].mask.at<uint8_t>(0, 3), 255);
  EXPECT_EQ((*out)[0].mask.at<uint8_t>(16, 0), 255);
  EXPECT_NEAR((*out)[1].score, 0.7f, 1e-6);
  EXPECT_EQ((*out)[1].box, cv::Rect(80, 16, 32, 32));  // input (40..56, 24..40), all black
  EXPECT_EQ((*out)[1].area_px, 32 * 32);
}

TEST(OnnxSegmenter, FruitClassesThroughTheFactory) {
  SegmenterOptions options;
  options.backend = "onnx";
  options.model_path = TINY_YOLOV8SEG_ONNX;
  options.onnx = TinyOptions();
  options.onnx.fruit_classes = {0};
  absl::StatusOr<std::unique_ptr<Segmenter>> segmenter = MakeSegmenter(options);
  ASSERT_TRUE(segmenter.ok()) << segmenter.status();
  absl::StatusOr<std::vector<Instance>> out = (*segmenter)->Segment(TinyImage());
  ASSERT_TRUE(out.ok()) << out.status();
  ASSERT_EQ(out->size(), 1u);
  EXPECT_EQ((*out)[0].box, cv::Rect(32, 16, 32, 32));
  // A white square elsewhere: anchor 0's box now holds black cells only, so its mask is empty.
  cv::Mat moved = cv::Mat::zeros(64, 128, CV_8UC3);
  moved(cv::Rect(0, 0, 16, 16)).setTo(cv::Scalar(255, 255, 255));
  out = (*segmenter)->Segment(moved);
  ASSERT_TRUE(out.ok());
  EXPECT_TRUE(out->empty());
}

TEST(OnnxSegmenter, ErrorsAreStatuses) {
  EXPECT_EQ(OnnxSegmenter::Load("/nonexistent.onnx", TinyOptions(), 1).status().code(),
            absl::StatusCode::kNotFound);
  const std::string garbage = testing::TempDir() + "/garbage.onnx";
  std::ofstream(garbage) << "not a model";
  EXPECT_EQ(OnnxSegmenter::Load(garbage, TinyOptions(), 1).status().code(),
            absl::StatusCode::kInvalidArgument);
  absl::StatusOr<std::unique_ptr<OnnxSegmenter>> segmenter =
      OnnxSegmenter::Load(TINY_YOLOV8SEG_ONNX, TinyOptions(), 1);
  ASSERT_TRUE(segmenter.ok());
  EXPECT_EQ((*segmenter)->Segment(cv::Mat::zeros(8, 8, CV_8UC1)).status().code(),
            absl::StatusCode::kInvalidArgument);
  // The model's input is 64x64: another input size fails inside OpenCV, as a status.
  OnnxOptions wrong = TinyOptions();
  wrong.input_size = 96;
  segmenter = OnnxSegmenter::Load(TINY_YOLOV8SEG_ONNX, wrong, 1);
  ASSERT_TRUE(segmenter.ok());
  EXPECT_FALSE((*segmenter)->Segment(TinyImage()).ok());
}

}  // namespace
}  // namespace orchard::segmentation
