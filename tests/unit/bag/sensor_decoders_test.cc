// Copyright 2024 Orchard4D authors.
//
// The frame source's decoders: PointCloud2 (ouster-ros, xyz, xyzi), Image
// (rgb8, bgr8, mono8, Bayer, mono16 masks), CompressedImage (jpeg, png).

#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/PointCloud2.h>
#include <sensor_msgs/PointField.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "server/bag/image_decoder.h"
#include "server/bag/point_cloud_decoder.h"

namespace orchard::bag {
namespace {

using sensor_msgs::PointField;
using ::testing::ElementsAre;
using ::testing::FloatEq;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

PointField Field(const std::string& name, uint32_t offset, uint8_t type) {
  PointField field;
  field.name = name;
  field.offset = offset;
  field.datatype = type;
  field.count = 1;
  return field;
}

template <typename T>
void Put(std::vector<uint8_t>& data, size_t at, T value) {
  std::memcpy(data.data() + at, &value, sizeof(T));
}

// The ouster-ros layout (as the simulator writes it): 48-byte points.
sensor_msgs::PointCloud2 OusterCloud(int rows, int columns) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.stamp = ros::Time(1718000000, 500000000);
  cloud.height = rows;
  cloud.width = columns;
  cloud.fields = {
      Field("x", 0, PointField::FLOAT32),    Field("y", 4, PointField::FLOAT32),
      Field("z", 8, PointField::FLOAT32),    Field("intensity", 16, PointField::FLOAT32),
      Field("t", 20, PointField::UINT32),    Field("reflectivity", 24, PointField::UINT16),
      Field("ring", 26, PointField::UINT16), Field("ambient", 28, PointField::UINT16),
      Field("range", 32, PointField::UINT32)};
  cloud.point_step = 48;
  cloud.row_step = cloud.point_step * cloud.width;
  cloud.data.assign(static_cast<size_t>(cloud.row_step) * rows, 0);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < columns; ++c) {
      const size_t at = (static_cast<size_t>(r) * columns + c) * 48;
      Put<float>(cloud.data, at + 0, 1.0f + c);
      Put<float>(cloud.data, at + 4, 0.5f * r);
      Put<float>(cloud.data, at + 8, -0.25f);
      Put<float>(cloud.data, at + 16, 77.0f);
      Put<uint32_t>(cloud.data, at + 20, static_cast<uint32_t>(c) * 1000000u);  // 1 ms a column
      Put<uint16_t>(cloud.data, at + 26, static_cast<uint16_t>(r));
      Put<uint32_t>(cloud.data, at + 32, 1234u);
    }
  }
  return cloud;
}

TEST(PointCloudDecoderTest, OusterLayoutDropsInvalidReturnsAndKeepsTimes) {
  sensor_msgs::PointCloud2 cloud = OusterCloud(2, 4);
  // Row 0, column 1: no return (zero xyz); row 1, column 2: NaN; row 1, column 3: inf.
  Put<float>(cloud.data, 1 * 48 + 0, 0.0f);
  Put<float>(cloud.data, 1 * 48 + 4, 0.0f);
  Put<float>(cloud.data, 1 * 48 + 8, 0.0f);
  Put<float>(cloud.data, 6 * 48 + 4, std::numeric_limits<float>::quiet_NaN());
  Put<float>(cloud.data, 7 * 48 + 8, std::numeric_limits<float>::infinity());

  absl::StatusOr<fusion::LidarScan> scan = DecodePointCloud(cloud);
  ASSERT_TRUE(scan.ok()) << scan.status();
  EXPECT_DOUBLE_EQ(scan->stamp_s, 1718000000.5);
  ASSERT_EQ(scan->points.size(), 5u);
  ASSERT_EQ(scan->time_offset_s.size(), 5u);
  // Kept: (r0,c0), (r0,c2), (r0,c3), (r1,c0), (r1,c1).
  EXPECT_EQ(scan->points[0], Eigen::Vector3f(1.0f, 0.0f, -0.25f));
  EXPECT_EQ(scan->points[1], Eigen::Vector3f(3.0f, 0.0f, -0.25f));
  EXPECT_EQ(scan->points[3], Eigen::Vector3f(1.0f, 0.5f, -0.25f));
  EXPECT_EQ(scan->points[4], Eigen::Vector3f(2.0f, 0.5f, -0.25f));
  EXPECT_THAT(scan->time_offset_s, ElementsAre(FloatEq(0.0f), FloatEq(0.002f), FloatEq(0.003f),
                                               FloatEq(0.0f), FloatEq(0.001f)));
}

TEST(PointCloudDecoderTest, PlainXyzHasNoTimes) {
  sensor_msgs::PointCloud2 cloud;
  cloud.height = 1;
  cloud.width = 3;
  cloud.fields = {Field("x", 0, PointField::FLOAT32), Field("y", 4, PointField::FLOAT32),
                  Field("z", 8, PointField::FLOAT32)};
  cloud.point_step = 12;
  cloud.row_step = 36;
  cloud.data.resize(36);
  for (int i = 0; i < 9; ++i) Put<float>(cloud.data, i * 4, static_cast<float>(i + 1));
  absl::StatusOr<fusion::LidarScan> scan = DecodePointCloud(cloud);
  ASSERT_TRUE(scan.ok()) << scan.status();
  ASSERT_EQ(scan->points.size(), 3u);
  EXPECT_EQ(scan->points[2], Eigen::Vector3f(7, 8, 9));
  EXPECT_THAT(scan->time_offset_s, IsEmpty());
}

TEST(PointCloudDecoderTest, XyziWithUnusualOffsetsAndRowPadding) {
  // z, x, intensity, y order in a 20-byte point; rows padded by 8 bytes.
  sensor_msgs::PointCloud2 cloud;
  cloud.height = 2;
  cloud.width = 2;
  cloud.fields = {Field("z", 0, PointField::FLOAT32), Field("x", 4, PointField::FLOAT32),
                  Field("intensity", 8, PointField::FLOAT32), Field("y", 16, PointField::FLOAT32)};
  cloud.point_step = 20;
  cloud.row_step = 48;
  cloud.data.assign(96, 0xEE);  // padding bytes are garbage
  for (int r = 0; r < 2; ++r) {
    for (int c = 0; c < 2; ++c) {
      const size_t at = r * 48 + c * 20;
      Put<float>(cloud.data, at + 0, 30.0f + r);
      Put<float>(cloud.data, at + 4, 10.0f + c);
      Put<float>(cloud.data, at + 8, 5.0f);
      Put<float>(cloud.data, at + 16, 20.0f);
    }
  }
  absl::StatusOr<fusion::LidarScan> scan = DecodePointCloud(cloud);
  ASSERT_TRUE(scan.ok()) << scan.status();
  ASSERT_EQ(scan->points.size(), 4u);
  EXPECT_EQ(scan->points[0], Eigen::Vector3f(10, 20, 30));
  EXPECT_EQ(scan->points[3], Eigen::Vector3f(11, 20, 31));
  EXPECT_THAT(scan->time_offset_s, IsEmpty());
}

TEST(PointCloudDecoderTest, RejectsBigEndianMissingFieldsAndOtherTypes) {
  sensor_msgs::PointCloud2 big = OusterCloud(1, 2);
  big.is_bigendian = true;
  EXPECT_THAT(DecodePointCloud(big).status().message(), HasSubstr("big-endian"));
  EXPECT_TRUE(absl::IsInvalidArgument(DecodePointCloud(big).status()));

  sensor_msgs::PointCloud2 no_z = OusterCloud(1, 2);
  no_z.fields.erase(no_z.fields.begin() + 2);
  EXPECT_THAT(DecodePointCloud(no_z).status().message(), HasSubstr("no x, y, z"));

  sensor_msgs::PointCloud2 doubles = OusterCloud(1, 2);
  doubles.fields[0].datatype = PointField::FLOAT64;
  EXPECT_THAT(DecodePointCloud(doubles).status().message(),
              HasSubstr("'x' is FLOAT64, expected FLOAT32"));

  sensor_msgs::PointCloud2 float_t = OusterCloud(1, 2);
  float_t.fields[4].datatype = PointField::FLOAT32;
  EXPECT_THAT(DecodePointCloud(float_t).status().message(), HasSubstr("'t' is FLOAT32"));
}

TEST(PointCloudDecoderTest, TruncatedDataIsDataLoss) {
  sensor_msgs::PointCloud2 cloud = OusterCloud(2, 4);
  cloud.data.resize(cloud.data.size() - 1);
  const absl::Status status = DecodePointCloud(cloud).status();
  EXPECT_TRUE(absl::IsDataLoss(status)) << status;
  EXPECT_THAT(status.message(), HasSubstr("2 x 4 points"));
}

// A 6x4 BGR test image with distinct pixels.
cv::Mat TestBgr() {
  cv::Mat bgr(4, 6, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) {
      bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(10 * x, 50 + 10 * y, 200 - 5 * x - 7 * y);
    }
  }
  return bgr;
}

sensor_msgs::Image ImageMessage(const cv::Mat& pixels, const std::string& encoding,
                                int padding_bytes) {
  sensor_msgs::Image image;
  image.width = pixels.cols;
  image.height = pixels.rows;
  image.encoding = encoding;
  const size_t row = pixels.cols * pixels.elemSize();
  image.step = static_cast<uint32_t>(row + padding_bytes);
  image.data.assign(static_cast<size_t>(image.step) * image.height, 0xAB);
  for (int y = 0; y < pixels.rows; ++y) {
    std::memcpy(image.data.data() + y * image.step, pixels.ptr(y), row);
  }
  return image;
}

bool SameMat(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

TEST(ImageDecoderTest, Rgb8WithRowPaddingBecomesBgr) {
  const cv::Mat bgr = TestBgr();
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  absl::StatusOr<cv::Mat> decoded = DecodeImage(ImageMessage(rgb, "rgb8", 5));
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_TRUE(SameMat(*decoded, bgr));
}

TEST(ImageDecoderTest, Bgr8Mono8AndRgba8) {
  const cv::Mat bgr = TestBgr();
  absl::StatusOr<cv::Mat> same = DecodeImage(ImageMessage(bgr, "bgr8", 3));
  ASSERT_TRUE(same.ok()) << same.status();
  EXPECT_TRUE(SameMat(*same, bgr));

  cv::Mat gray(3, 5, CV_8UC1);
  for (int i = 0; i < 15; ++i) gray.data[i] = static_cast<uint8_t>(i * 11);
  absl::StatusOr<cv::Mat> mono = DecodeImage(ImageMessage(gray, "mono8", 1));
  ASSERT_TRUE(mono.ok()) << mono.status();
  ASSERT_EQ(mono->type(), CV_8UC3);
  EXPECT_EQ(mono->at<cv::Vec3b>(2, 4), cv::Vec3b(154, 154, 154));

  cv::Mat rgba;
  cv::cvtColor(bgr, rgba, cv::COLOR_BGR2RGBA);
  absl::StatusOr<cv::Mat> from_rgba = DecodeImage(ImageMessage(rgba, "rgba8", 0));
  ASSERT_TRUE(from_rgba.ok()) << from_rgba.status();
  EXPECT_TRUE(SameMat(*from_rgba, bgr));
}

// Mosaics a uniform colour with the ROS pattern named by the encoding (the
// top-left 2x2: "rggb" is R G / G B), demosaics it and checks the colour.
TEST(ImageDecoderTest, BayerPatternsDemosaicToTheMosaickedColour) {
  const cv::Vec3b color(30, 120, 220);  // B, G, R: all different
  for (const std::string pattern : {"rggb", "bggr", "gbrg", "grbg"}) {
    SCOPED_TRACE(pattern);
    cv::Mat raw(8, 10, CV_8UC1);
    for (int y = 0; y < raw.rows; ++y) {
      for (int x = 0; x < raw.cols; ++x) {
        const char c = pattern[(y % 2) * 2 + (x % 2)];
        raw.at<uint8_t>(y, x) = color[c == 'b' ? 0 : (c == 'g' ? 1 : 2)];
      }
    }
    absl::StatusOr<cv::Mat> decoded = DecodeImage(ImageMessage(raw, "bayer_" + pattern + "8", 2));
    ASSERT_TRUE(decoded.ok()) << decoded.status();
    ASSERT_EQ(decoded->type(), CV_8UC3);
    ASSERT_EQ(decoded->size(), raw.size());
    for (const cv::Point p : {cv::Point(3, 3), cv::Point(4, 4), cv::Point(4, 3), cv::Point(5, 2)}) {
      const cv::Vec3b got = decoded->at<cv::Vec3b>(p);
      for (int ch = 0; ch < 3; ++ch) {
        EXPECT_NEAR(got[ch], color[ch], 2) << "channel " << ch << " at " << p;
      }
    }
  }
}

TEST(ImageDecoderTest, UnsupportedEncodingAndShortDataAreErrors) {
  const cv::Mat bgr = TestBgr();
  const absl::Status yuv = DecodeImage(ImageMessage(bgr, "yuv422", 0)).status();
  EXPECT_TRUE(absl::IsInvalidArgument(yuv)) << yuv;
  EXPECT_THAT(yuv.message(), HasSubstr("'yuv422'"));

  sensor_msgs::Image short_image = ImageMessage(bgr, "bgr8", 0);
  short_image.data.resize(short_image.data.size() - 2);
  EXPECT_TRUE(absl::IsDataLoss(DecodeImage(short_image).status()));

  sensor_msgs::Image narrow_step = ImageMessage(bgr, "bgr8", 0);
  narrow_step.step = 10;
  EXPECT_TRUE(absl::IsDataLoss(DecodeImage(narrow_step).status()));
}

TEST(ImageDecoderTest, Mono16MasksInBothByteOrdersAndMono8) {
  cv::Mat labels(3, 4, CV_16UC1);
  for (int i = 0; i < 12; ++i) labels.at<uint16_t>(i / 4, i % 4) = static_cast<uint16_t>(i * 300);
  absl::StatusOr<cv::Mat> decoded = DecodeMask(ImageMessage(labels, "mono16", 2));
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  EXPECT_TRUE(SameMat(*decoded, labels));

  sensor_msgs::Image big = ImageMessage(labels, "16UC1", 0);
  big.is_bigendian = 1;
  for (size_t i = 0; i + 1 < big.data.size(); i += 2) std::swap(big.data[i], big.data[i + 1]);
  absl::StatusOr<cv::Mat> swapped = DecodeMask(big);
  ASSERT_TRUE(swapped.ok()) << swapped.status();
  EXPECT_TRUE(SameMat(*swapped, labels));

  cv::Mat small(2, 2, CV_8UC1, cv::Scalar(7));
  absl::StatusOr<cv::Mat> widened = DecodeMask(ImageMessage(small, "mono8", 0));
  ASSERT_TRUE(widened.ok()) << widened.status();
  EXPECT_EQ(widened->type(), CV_16UC1);
  EXPECT_EQ(widened->at<uint16_t>(1, 1), 7);

  EXPECT_TRUE(absl::IsInvalidArgument(DecodeMask(ImageMessage(TestBgr(), "rgb8", 0)).status()));
}

sensor_msgs::CompressedImage Compressed(const cv::Mat& image, const std::string& ext,
                                        const std::string& format) {
  std::vector<uint8_t> bytes;
  EXPECT_TRUE(cv::imencode(ext, image, bytes));
  sensor_msgs::CompressedImage message;
  message.format = format;
  message.data = bytes;
  return message;
}

TEST(ImageDecoderTest, CompressedJpegPngAndMasks) {
  cv::Mat bgr(16, 16, CV_8UC3, cv::Scalar(40, 140, 210));
  absl::StatusOr<cv::Mat> jpeg =
      DecodeCompressedImage(Compressed(bgr, ".jpg", "rgb8; jpeg compressed bgr8"));
  ASSERT_TRUE(jpeg.ok()) << jpeg.status();
  EXPECT_LE(cv::norm(*jpeg, bgr, cv::NORM_INF), 4.0);

  const cv::Mat test = TestBgr();
  absl::StatusOr<cv::Mat> png = DecodeCompressedImage(Compressed(test, ".png", "png"));
  ASSERT_TRUE(png.ok()) << png.status();
  EXPECT_TRUE(SameMat(*png, test));

  cv::Mat labels(5, 7, CV_16UC1, cv::Scalar(0));
  labels.at<uint16_t>(2, 3) = 513;
  absl::StatusOr<cv::Mat> mask = DecodeCompressedMask(Compressed(labels, ".png", "mono16; png"));
  ASSERT_TRUE(mask.ok()) << mask.status();
  EXPECT_TRUE(SameMat(*mask, labels));

  EXPECT_TRUE(
      absl::IsInvalidArgument(DecodeCompressedMask(Compressed(labels, ".png", "jpeg")).status()));
  EXPECT_TRUE(absl::IsInvalidArgument(
      DecodeCompressedMask(Compressed(test, ".png", "png")).status()));  // 3 channels

  sensor_msgs::CompressedImage garbage;
  garbage.format = "jpeg";
  garbage.data.assign(64, 7);
  EXPECT_TRUE(absl::IsDataLoss(DecodeCompressedImage(garbage).status()));
  garbage.format = "compressedDepth";
  EXPECT_TRUE(absl::IsInvalidArgument(DecodeCompressedImage(garbage).status()));
}

TEST(ImageDecoderTest, CompressedBayerIsDemosaicedAfterDecoding) {
  const cv::Vec3b color(30, 120, 220);
  cv::Mat raw(8, 8, CV_8UC1);
  for (int y = 0; y < 8; ++y) {
    for (int x = 0; x < 8; ++x) {
      // bggr: B G / G R
      raw.at<uint8_t>(y, x) = color[(y % 2 == 0) ? (x % 2 == 0 ? 0 : 1) : (x % 2 == 0 ? 1 : 2)];
    }
  }
  absl::StatusOr<cv::Mat> decoded =
      DecodeCompressedImage(Compressed(raw, ".png", "bayer_bggr8; png compressed"));
  ASSERT_TRUE(decoded.ok()) << decoded.status();
  const cv::Vec3b got = decoded->at<cv::Vec3b>(4, 4);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], color[ch], 2) << ch;
}

}  // namespace
}  // namespace orchard::bag
