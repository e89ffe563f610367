#include "detection_table.h"

#include <cstdint>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"

namespace orchard::sim {

std::string DetectionCsvHeader() {
  return "image,stamp,label,u,v,area_px,visible_px,full_px,depth_m,fruits\n";
}

void AppendDetectionRows(int image, double stamp, const FruitMasks& masks,
                         const OrchardModel& model, std::string& csv) {
  const size_t labels = masks.label_truth.size();
  std::vector<double> sum_u(labels + 1, 0.0), sum_v(labels + 1, 0.0);
  std::vector<int64_t> area(labels + 1, 0);
  for (int y = 0; y < masks.labels.rows; ++y) {
    const auto* row = masks.labels.ptr<uint16_t>(y);
    for (int x = 0; x < masks.labels.cols; ++x) {
      const uint16_t k = row[x];
      if (k == 0 || k > labels) continue;
      sum_u[k] += x;
      sum_v[k] += y;
      ++area[k];
    }
  }
  for (size_t k = 1; k <= labels; ++k) {
    if (area[k] == 0) continue;
    const FruitMasks::LabelTruth& truth = masks.label_truth[k - 1];
    std::vector<std::string> ids;
    for (int f : truth.fruits) ids.push_back(model.fruits[f].id);
    absl::StrAppend(&csv, image, ",", absl::StrFormat("%.6f", stamp), ",", k, ",",
                    absl::StrFormat("%.3f,%.3f", sum_u[k] / area[k], sum_v[k] / area[k]), ",",
                    area[k], ",", truth.visible_px, ",", truth.full_px, ",",
                    absl::StrFormat("%.4f", truth.depth_m), ",", absl::StrJoin(ids, ";"), "\n");
  }
}

}  // namespace orchard::sim
