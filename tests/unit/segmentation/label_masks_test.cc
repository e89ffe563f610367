#include "segmentation/label_masks.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace orchard::segmentation {
namespace {

TEST(InstancesFromLabels, TightBoxesBoxSizedMasksInLabelOrder) {
  cv::Mat labels = cv::Mat::zeros(40, 60, CV_16UC1);
  labels(cv::Rect(10, 5, 8, 6)).setTo(3);
  labels.at<uint16_t>(20, 30) = 1;  // one pixel: below the minimum area
  cv::circle(labels, cv::Point(40, 25), 6, cv::Scalar(2), cv::FILLED);
  labels.at<uint16_t>(39, 59) = 3;  // label 3 has a far pixel too

  const std::vector<Instance> out = InstancesFromLabels(labels, 4);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_EQ(out[0].label, 2);
  EXPECT_EQ(out[0].box, cv::Rect(34, 19, 13, 13));
  EXPECT_EQ(out[0].area_px, cv::countNonZero(labels == 2));
  EXPECT_EQ(out[1].label, 3);
  EXPECT_EQ(out[1].box, cv::Rect(10, 5, 50, 35));
  EXPECT_EQ(out[1].area_px, 8 * 6 + 1);
  for (const Instance& inst : out) {
    EXPECT_EQ(inst.mask.type(), CV_8UC1);
    EXPECT_EQ(inst.mask.size(), inst.box.size());
    EXPECT_EQ(cv::countNonZero(inst.mask), inst.area_px);
    cv::Mat expected = labels(inst.box) == inst.label;
    EXPECT_EQ(cv::countNonZero(expected != inst.mask), 0);
  }
  EXPECT_EQ(out[1].mask.at<uint8_t>(34, 49), 255);
  EXPECT_EQ(out[1].mask.at<uint8_t>(0, 49), 0);
}

TEST(InstancesFromLabels, EmptyAndWrongTypes) {
  EXPECT_TRUE(InstancesFromLabels(cv::Mat::zeros(10, 10, CV_16UC1), 1).empty());
  EXPECT_TRUE(InstancesFromLabels(cv::Mat(), 1).empty());
  EXPECT_TRUE(InstancesFromLabels(cv::Mat::ones(10, 10, CV_8UC1), 1).empty());
}

TEST(LabelMaskSegmenter, SegmentsALabelImageAndRejectsColour) {
  LabelMaskSegmenter segmenter(1);
  cv::Mat labels = cv::Mat::zeros(8, 8, CV_16UC1);
  labels.at<uint16_t>(2, 3) = 7;
  absl::StatusOr<std::vector<Instance>> out = segmenter.Segment(labels);
  ASSERT_TRUE(out.ok());
  ASSERT_EQ(out->size(), 1u);
  EXPECT_EQ((*out)[0].box, cv::Rect(3, 2, 1, 1));
  EXPECT_EQ((*out)[0].label, 7);
  EXPECT_EQ(segmenter.Segment(cv::Mat::zeros(8, 8, CV_8UC3)).status().code(),
            absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace orchard::segmentation
