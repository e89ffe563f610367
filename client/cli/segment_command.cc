// orchard segment IMAGE... [--backend builtin|onnx] [--model FILE] [--out DIR]: local, no server.
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "segmentation/segmenter.h"

namespace orchard::cli {
namespace {

namespace fs = std::filesystem;
using segmentation::Instance;

struct SegmentArgs {
  std::vector<std::string> images;
  std::string backend = "builtin";
  std::string model;
  std::string out_dir;
  int min_area_px = segmentation::SegmenterOptions().min_area_px;
};

CliError StatusError(const absl::Status& status) {
  return CliError(std::string(status.message()), absl::StatusCodeToString(status.code()));
}

cv::Mat ReadImage(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw CliError("image not found: " + path, "NOT_FOUND");
  cv::Mat image;
  try {
    image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception&) {
    image.release();
  }
  if (image.empty()) {
    throw CliError("cannot read image " + path + " (PNG or JPEG expected)", "INVALID_ARGUMENT");
  }
  return image;
}

// The label image (CV_16U, instance k = k, the best score on top) and a tinted overlay.
void WriteOutputs(const std::string& dir, const std::string& image_path, const cv::Mat& bgr,
                  const std::vector<Instance>& found) {
  cv::Mat labels = cv::Mat::zeros(bgr.size(), CV_16UC1);
  for (size_t i = found.size(); i-- > 0;) {
    labels(found[i].box).setTo(static_cast<double>(i + 1), found[i].mask);
  }
  cv::Mat overlay = bgr.clone();
  for (size_t i = 0; i < found.size(); ++i) {
    const Instance& inst = found[i];
    const cv::Scalar colour((53 * i + 90) % 256, (97 * i + 200) % 256, 255);
    cv::Mat tint(inst.box.size(), CV_8UC3, colour);
    cv::Mat blended;
    cv::addWeighted(overlay(inst.box), 0.45, tint, 0.55, 0.0, blended);
    blended.copyTo(overlay(inst.box), inst.mask);
    cv::rectangle(overlay, inst.box, colour, 1);
  }
  const std::string stem = (fs::path(dir) / fs::path(image_path).stem()).string();
  if (!cv::imwrite(stem + "_mask.png", labels) || !cv::imwrite(stem + "_overlay.png", overlay)) {
    throw CliError("cannot write masks under " + dir, "PERMISSION_DENIED");
  }
}

int RunSegment(const GlobalOptions& global, const SegmentArgs& args) {
  if (args.backend != "builtin" && args.backend != "onnx") {
    throw UsageError("unknown --backend '" + args.backend + "' (builtin or onnx)");
  }
  segmentation::SegmenterOptions options;
  options.backend = args.backend;
  options.model_path = args.model;
  options.min_area_px = args.min_area_px;
  if (args.backend == "onnx" && args.model.empty()) {
    throw UsageError("--backend onnx needs --model FILE");
  }
  absl::StatusOr<std::unique_ptr<segmentation::Segmenter>> segmenter =
      segmentation::MakeSegmenter(options);
  if (!segmenter.ok()) throw StatusError(segmenter.status());
  if (!args.out_dir.empty()) {
    std::error_code error;
    fs::create_directories(args.out_dir, error);
    if (error) throw CliError("cannot create " + args.out_dir, "PERMISSION_DENIED");
  }

  nlohmann::json document = nlohmann::json::array();
  Table table({"IMAGE", "K", "BOX", "SCORE", "AREA_PX"});
  size_t total = 0;
  for (const std::string& path : args.images) {
    const cv::Mat bgr = ReadImage(path);
    absl::StatusOr<std::vector<Instance>> found = (*segmenter)->Segment(bgr);
    if (!found.ok()) throw StatusError(found.status());
    if (!args.out_dir.empty()) WriteOutputs(args.out_dir, path, bgr, *found);
    nlohmann::json detections = nlohmann::json::array();
    for (size_t i = 0; i < found->size(); ++i) {
      const Instance& d = (*found)[i];
      const cv::Rect& b = d.box;
      detections.push_back({{"box", {b.x, b.y, b.x + b.width, b.y + b.height}},
                            {"score", d.score},
                            {"area_px", d.area_px}});
      table.AddRow({path, std::to_string(i + 1),
                    std::to_string(b.x) + "," + std::to_string(b.y) + "," +
                        std::to_string(b.x + b.width) + "," + std::to_string(b.y + b.height),
                    FormatDouble(d.score, 2), std::to_string(d.area_px)});
    }
    if (found->empty()) table.AddRow({path, "-", "-", "-", "-"});
    total += found->size();
    document.push_back({{"image", path}, {"detections", detections}});
  }
  if (global.json) {
    PrintJson(document, std::cout);
  } else {
    table.Print(std::cout);
    std::cout << args.images.size() << " image(s), " << total << " detection(s), backend "
              << (*segmenter)->Name() << "\n";
  }
  return kExitOk;
}

}  // namespace

void AddSegmentCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<SegmentArgs>();
  CLI::App* cmd = app.add_subcommand(
      "segment", "local: fruit instances in image files (PNG/JPEG) with a segmentation backend");
  cmd->add_option("images", args->images, "image files")->required();
  cmd->add_option("--backend", args->backend, "builtin (no weights) or onnx (YOLOv8-seg)")
      ->capture_default_str();
  cmd->add_option("--model", args->model, "YOLOv8-seg ONNX file (backend onnx)");
  cmd->add_option("--out", args->out_dir,
                  "write per image STEM_mask.png (16-bit labels, instance k = k) and "
                  "STEM_overlay.png here");
  cmd->add_option("--min-area", args->min_area_px, "drop instances below this many pixels")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->callback(
      [&action, &global, args] { action = [&global, args] { return RunSegment(global, *args); }; });
}

}  // namespace orchard::cli
