#include <gtest/gtest.h>

#include "segmentation/segmenter.h"

namespace orchard::segmentation {
namespace {

TEST(SegmenterOptions, DefaultsAreValidAndBuiltin) {
  SegmenterOptions options;
  EXPECT_TRUE(options.Validate().ok());
  EXPECT_EQ(options.backend, "builtin");
  absl::StatusOr<std::unique_ptr<Segmenter>> segmenter = MakeSegmenter(options);
  ASSERT_TRUE(segmenter.ok());
  EXPECT_EQ((*segmenter)->Name(), "builtin");
}

TEST(SegmenterOptions, MasksBackend) {
  SegmenterOptions options;
  options.backend = "masks";
  absl::StatusOr<std::unique_ptr<Segmenter>> segmenter = MakeSegmenter(options);
  ASSERT_TRUE(segmenter.ok());
  EXPECT_EQ((*segmenter)->Name(), "masks");
}

TEST(SegmenterOptions, RejectsBadValues) {
  SegmenterOptions options;
  options.backend = "yolo";
  EXPECT_EQ(options.Validate().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(MakeSegmenter(options).status().code(), absl::StatusCode::kInvalidArgument);

  options = SegmenterOptions();
  options.min_area_px = 0;
  EXPECT_FALSE(options.Validate().ok());

  options = SegmenterOptions();
  options.backend = "onnx";
  EXPECT_FALSE(options.Validate().ok());  // no model
  options.model_path = "/nonexistent/model.onnx";
  EXPECT_TRUE(options.Validate().ok());
  EXPECT_EQ(MakeSegmenter(options).status().code(), absl::StatusCode::kNotFound);
  options.onnx.input_size = 100;
  EXPECT_FALSE(options.Validate().ok());
  options.onnx = OnnxOptions();
  options.onnx.mask_threshold = 1.0f;
  EXPECT_FALSE(options.Validate().ok());
  options.onnx = OnnxOptions();
  options.onnx.fruit_classes = {-1};
  EXPECT_FALSE(options.Validate().ok());

  options = SegmenterOptions();
  options.builtin.work_scale = 0.0;
  EXPECT_FALSE(options.Validate().ok());
  options.builtin = BuiltinOptions();
  options.builtin.green_hue_high = 5;  // below the red end
  EXPECT_FALSE(options.Validate().ok());
  options.builtin = BuiltinOptions();
  options.builtin.min_circle_fill = 1.5;
  EXPECT_FALSE(options.Validate().ok());
}

}  // namespace
}  // namespace orchard::segmentation
