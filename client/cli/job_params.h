#pragma once

// The localization options of `orchard upload`: --params-file FILE.json (a
// JSON object) and repeatable --param key=value, applied in that order (a
// --param replaces the file's value of the same key). A value is taken as
// JSON when it parses as JSON (false, 0.2, "text", [1, 2]), else as a string
// (builtin, model.onnx). Keys are not checked here: the job checks them.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/status/status.h"

namespace orchard::cli {

nlohmann::json ParseParamValue(const std::string& text);

// Sets *out to the options object (empty: none given). INVALID_ARGUMENT for a
// --param without '=' or with an empty key, a file that is not a JSON object;
// NOT_FOUND for an unreadable file. `params_file` empty: no file.
absl::Status BuildJobParameters(const std::vector<std::string>& params,
                                const std::string& params_file, nlohmann::json* out);

}  // namespace orchard::cli
