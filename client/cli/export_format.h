#pragma once

#include <nlohmann/json.hpp>
#include <ostream>

#include "orchard/v1/query.pb.h"

namespace orchard::cli {

// The `orchard export --format json` document of INTERFACES.md (keys in the
// schema's order).
nlohmann::ordered_json ExportToJson(const orchard::v1::ExportResponse& response);

// One CSV row per fruit, with a header line.
void WriteExportCsv(const orchard::v1::ExportResponse& response, std::ostream& out);

}  // namespace orchard::cli
