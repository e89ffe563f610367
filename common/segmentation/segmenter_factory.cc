#include <memory>
#include <string>

#include "segmentation/builtin_segmenter.h"
#include "segmentation/label_masks.h"
#include "segmentation/onnx_segmenter.h"
#include "segmentation/segmenter.h"

namespace orchard::segmentation {

absl::Status SegmenterOptions::Validate() const {
  if (min_area_px < 1) return absl::InvalidArgumentError("min_area_px must be >= 1");
  if (backend == "builtin") return builtin.Validate();
  if (backend == "onnx") {
    if (model_path.empty())
      return absl::InvalidArgumentError("the onnx backend needs a model file");
    return onnx.Validate();
  }
  if (backend == "masks") return absl::OkStatus();
  return absl::InvalidArgumentError("unknown segmentation backend '" + backend +
                                    "' (builtin, onnx or masks)");
}

absl::StatusOr<std::unique_ptr<Segmenter>> MakeSegmenter(const SegmenterOptions& options) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  if (options.backend == "builtin") {
    return std::make_unique<BuiltinSegmenter>(options.builtin, options.min_area_px);
  }
  if (options.backend == "masks") return std::make_unique<LabelMaskSegmenter>(options.min_area_px);
  absl::StatusOr<std::unique_ptr<OnnxSegmenter>> onnx =
      OnnxSegmenter::Load(options.model_path, options.onnx, options.min_area_px);
  if (!onnx.ok()) return onnx.status();
  return std::unique_ptr<Segmenter>(std::move(*onnx));
}

}  // namespace orchard::segmentation
