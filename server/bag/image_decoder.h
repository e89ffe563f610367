// Copyright 2024 Orchard4D authors.
//
// sensor_msgs/Image and sensor_msgs/CompressedImage -> OpenCV matrices:
// camera images to 8-bit BGR, fruit masks to 16-bit label images.
//
// Images: rgb8, bgr8, rgba8, bgra8, mono8 and the 8-bit Bayer encodings
// (bayer_rggb8, bayer_bggr8, bayer_gbrg8, bayer_grbg8, demosaiced by OpenCV);
// compressed jpeg / png (a "bayer_xxxx8; png compressed" format is
// demosaiced after decoding). Masks: mono16 / 16UC1 (either byte order),
// mono8 / 8UC1; compressed png (8 or 16 bit, one channel).
//
// Errors: InvalidArgument for encodings and formats not read here (the
// message names the encoding); DataLoss for a damaged payload (data shorter
// than step * height, undecodable compressed bytes).

#ifndef ORCHARD_SERVER_BAG_IMAGE_DECODER_H_
#define ORCHARD_SERVER_BAG_IMAGE_DECODER_H_

#include <sensor_msgs/CompressedImage.h>
#include <sensor_msgs/Image.h>

#include <opencv2/core.hpp>
#include <string>

#include "absl/status/statusor.h"

namespace orchard::bag {

// CV_8UC3, BGR, a fresh buffer (not sharing the message's).
absl::StatusOr<cv::Mat> DecodeImage(const sensor_msgs::Image& image);
absl::StatusOr<cv::Mat> DecodeCompressedImage(const sensor_msgs::CompressedImage& image);

// CV_16UC1 labels (0 background), a fresh buffer.
absl::StatusOr<cv::Mat> DecodeMask(const sensor_msgs::Image& image);
absl::StatusOr<cv::Mat> DecodeCompressedMask(const sensor_msgs::CompressedImage& image);

// OpenCV's demosaicing code (cv::COLOR_Bayer*2BGR) for a ROS Bayer encoding
// such as "bayer_rggb8" (named after the image's top-left 2x2 pattern), or -1.
int BayerToBgrCode(const std::string& encoding);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_IMAGE_DECODER_H_
