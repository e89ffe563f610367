#pragma once

// `orchard eval` output: the metrics report as one JSON document or as tables.

#include <nlohmann/json.hpp>
#include <ostream>

#include "metrics/evaluate.h"

namespace orchard::cli {

// Undefined values (empty optionals, statistics over no value) are null.
nlohmann::ordered_json EvalReportToJson(const metrics::EvalReport& report);

void PrintEvalReport(const metrics::EvalReport& report, std::ostream& out);

}  // namespace orchard::cli
