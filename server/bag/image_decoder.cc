// Copyright 2024 Orchard4D authors.

#include "server/bag/image_decoder.h"

#include <cstdint>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/string_view.h"

namespace orchard::bag {
namespace {

// The message's pixels as a matrix over its buffer (no copy), checking that
// step and data size agree with width, height and the pixel size.
absl::StatusOr<cv::Mat> Wrap(const sensor_msgs::Image& image, int type) {
  const uint64_t pixel_bytes = CV_ELEM_SIZE(type);
  const uint64_t row_bytes = uint64_t{image.width} * pixel_bytes;
  if (image.width == 0 || image.height == 0) {
    return absl::DataLossError(absl::StrCat("empty ", image.width, " x ", image.height, " image"));
  }
  if (image.step < row_bytes) {
    return absl::DataLossError(absl::StrCat("step ", image.step, " is less than width ",
                                            image.width, " x ", pixel_bytes, " bytes"));
  }
  const uint64_t needed = uint64_t{image.step} * (image.height - 1) + row_bytes;
  if (image.data.size() < needed) {
    return absl::DataLossError(absl::StrCat(image.encoding, " image data has ", image.data.size(),
                                            " bytes, ", image.width, " x ", image.height,
                                            " with step ", image.step, " needs ", needed));
  }
  // cv::Mat wants a non-const pointer; the result is only read.
  auto* data = const_cast<uint8_t*>(image.data.data());
  return cv::Mat(static_cast<int>(image.height), static_cast<int>(image.width), type, data,
                 image.step);
}

absl::Status Unsupported(const std::string& what, const std::string& encoding) {
  return absl::InvalidArgumentError(
      absl::StrCat("unsupported ", what, " encoding '", encoding, "'"));
}

// "rgb8; jpeg compressed bgr8" -> ("rgb8", "jpeg"); "png" -> ("", "png").
struct CompressedFormat {
  std::string source_encoding;
  std::string codec;
};

CompressedFormat ParseFormat(const std::string& format) {
  CompressedFormat out;
  std::string lower = absl::AsciiStrToLower(format);
  const size_t semicolon = lower.find(';');
  std::string rest = lower;
  if (semicolon != std::string::npos) {
    out.source_encoding = std::string(absl::StripAsciiWhitespace(lower.substr(0, semicolon)));
    rest = lower.substr(semicolon + 1);
  }
  for (absl::string_view word : absl::StrSplit(rest, ' ', absl::SkipWhitespace())) {
    if (word == "jpeg" || word == "jpg" || word == "png") {
      out.codec = word == "jpg" ? "jpeg" : std::string(word);
      break;
    }
  }
  if (out.codec.empty() && (rest.find("jpeg") != std::string::npos)) out.codec = "jpeg";
  if (out.codec.empty() && (rest.find("png") != std::string::npos)) out.codec = "png";
  return out;
}

absl::StatusOr<cv::Mat> Decompress(const sensor_msgs::CompressedImage& image, int flags) {
  if (image.data.empty()) return absl::DataLossError("empty compressed image");
  const cv::Mat bytes(1, static_cast<int>(image.data.size()), CV_8UC1,
                      const_cast<uint8_t*>(image.data.data()));
  cv::Mat decoded;
  try {
    decoded = cv::imdecode(bytes, flags);
  } catch (const cv::Exception& e) {
    return absl::DataLossError(
        absl::StrCat("cannot decode '", image.format, "' image: ", e.what()));
  }
  if (decoded.empty()) {
    return absl::DataLossError(
        absl::StrCat("cannot decode '", image.format, "' image (", image.data.size(), " bytes)"));
  }
  return decoded;
}

}  // namespace

int BayerToBgrCode(const std::string& encoding) {
  // OpenCV names its Bayer codes after the second row's second and third
  // pixels, so ROS's top-left RGGB is OpenCV's "BG" pattern.
  if (encoding == "bayer_rggb8") return cv::COLOR_BayerBG2BGR;
  if (encoding == "bayer_bggr8") return cv::COLOR_BayerRG2BGR;
  if (encoding == "bayer_gbrg8") return cv::COLOR_BayerGR2BGR;
  if (encoding == "bayer_grbg8") return cv::COLOR_BayerGB2BGR;
  return -1;
}

absl::StatusOr<cv::Mat> DecodeImage(const sensor_msgs::Image& image) {
  const std::string& encoding = image.encoding;
  int type = -1;
  int code = -1;  // cv::cvtColor code; -1: copy as is
  if (encoding == "rgb8") {
    type = CV_8UC3;
    code = cv::COLOR_RGB2BGR;
  } else if (encoding == "bgr8") {
    type = CV_8UC3;
  } else if (encoding == "rgba8") {
    type = CV_8UC4;
    code = cv::COLOR_RGBA2BGR;
  } else if (encoding == "bgra8") {
    type = CV_8UC4;
    code = cv::COLOR_BGRA2BGR;
  } else if (encoding == "mono8" || encoding == "8UC1") {
    type = CV_8UC1;
    code = cv::COLOR_GRAY2BGR;
  } else if (const int bayer = BayerToBgrCode(encoding); bayer >= 0) {
    type = CV_8UC1;
    code = bayer;
  } else {
    return Unsupported("image", encoding);
  }
  absl::StatusOr<cv::Mat> wrapped = Wrap(image, type);
  if (!wrapped.ok()) return wrapped.status();
  cv::Mat bgr;
  if (code < 0) {
    wrapped->copyTo(bgr);
  } else {
    cv::cvtColor(*wrapped, bgr, code);
  }
  return bgr;
}

absl::StatusOr<cv::Mat> DecodeCompressedImage(const sensor_msgs::CompressedImage& image) {
  const CompressedFormat format = ParseFormat(image.format);
  if (format.codec.empty()) return Unsupported("compressed image", image.format);
  const int bayer = BayerToBgrCode(format.source_encoding);
  absl::StatusOr<cv::Mat> decoded =
      Decompress(image, bayer >= 0 ? cv::IMREAD_GRAYSCALE : cv::IMREAD_COLOR);
  if (!decoded.ok() || bayer < 0) return decoded;
  cv::Mat bgr;
  cv::cvtColor(*decoded, bgr, bayer);
  return bgr;
}

absl::StatusOr<cv::Mat> DecodeMask(const sensor_msgs::Image& image) {
  const std::string& encoding = image.encoding;
  if (encoding == "mono16" || encoding == "16UC1") {
    absl::StatusOr<cv::Mat> wrapped = Wrap(image, CV_16UC1);
    if (!wrapped.ok()) return wrapped.status();
    cv::Mat labels;
    // The message buffer may be unaligned for uint16; copy row by row bytes.
    labels.create(wrapped->rows, wrapped->cols, CV_16UC1);
    for (int y = 0; y < labels.rows; ++y) {
      std::memcpy(labels.ptr(y), wrapped->ptr(y), labels.cols * sizeof(uint16_t));
    }
    if (image.is_bigendian) {
      for (int y = 0; y < labels.rows; ++y) {
        auto* row = labels.ptr<uint16_t>(y);
        for (int x = 0; x < labels.cols; ++x) {
          row[x] = static_cast<uint16_t>((row[x] >> 8) | (row[x] << 8));
        }
      }
    }
    return labels;
  }
  if (encoding == "mono8" || encoding == "8UC1") {
    absl::StatusOr<cv::Mat> wrapped = Wrap(image, CV_8UC1);
    if (!wrapped.ok()) return wrapped.status();
    cv::Mat labels;
    wrapped->convertTo(labels, CV_16UC1);
    return labels;
  }
  return Unsupported("mask", encoding);
}

absl::StatusOr<cv::Mat> DecodeCompressedMask(const sensor_msgs::CompressedImage& image) {
  const CompressedFormat format = ParseFormat(image.format);
  if (format.codec != "png") return Unsupported("compressed mask (png only)", image.format);
  absl::StatusOr<cv::Mat> decoded = Decompress(image, cv::IMREAD_UNCHANGED);
  if (!decoded.ok()) return decoded;
  if (decoded->channels() != 1 || (decoded->depth() != CV_8U && decoded->depth() != CV_16U)) {
    return absl::InvalidArgumentError(absl::StrCat("png mask has ", decoded->channels(),
                                                   " channels of depth ", decoded->depth(),
                                                   "; expected one 8- or 16-bit channel"));
  }
  if (decoded->depth() == CV_16U) return decoded;
  cv::Mat labels;
  decoded->convertTo(labels, CV_16UC1);
  return labels;
}

}  // namespace orchard::bag
