#pragma once

// Reads the two inputs of `orchard eval` (../shared/INTERFACES.md): the simulator's
// ground_truth.json and an `orchard export --format json` document, into the plain values of
// common/metrics. Errors name the file and the field ("export.json: sessions[0].fruits[3].position:
// expected an array of 3 numbers").

#include <nlohmann/json.hpp>
#include <string>

#include "absl/status/statusor.h"
#include "metrics/estimate.h"
#include "metrics/truth.h"

namespace orchard::cli {

// `source` names the document in error messages (a file name).
absl::StatusOr<metrics::GroundTruth> GroundTruthFromJson(const nlohmann::json& document,
                                                         const std::string& source);
absl::StatusOr<metrics::EstimatedMap> EstimatedMapFromJson(const nlohmann::json& document,
                                                           const std::string& source);

// Read and parse a file: NotFound when it cannot be read, InvalidArgument when it is not JSON
// or does not follow the schema.
absl::StatusOr<metrics::GroundTruth> ReadGroundTruthFile(const std::string& path);
absl::StatusOr<metrics::EstimatedMap> ReadExportFile(const std::string& path);

}  // namespace orchard::cli
