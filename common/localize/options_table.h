#pragma once

// LocalizeOptions by dotted key ("fusion.depth_gating"): the parameters a job reports back and
// the ones a user may set per job.

#include <string>
#include <variant>
#include <vector>

#include "absl/status/status.h"
#include "localize/localize_options.h"
#include "nlohmann/json.hpp"

namespace orchard::localize {

struct OptionRef {
  std::string key;
  std::variant<bool*, int*, double*, std::string*> field;
};

std::vector<OptionRef> OptionRefs(LocalizeOptions& options);

// A flat JSON object of every key with its value.
nlohmann::json OptionsToJson(const LocalizeOptions& options);

// Applies a JSON object: flat dotted keys, nested objects, or both. Unknown keys and values of
// the wrong type are InvalidArgument naming the key; the result is then validated.
absl::Status ApplyOptionsJson(const nlohmann::json& values, LocalizeOptions* options);

}  // namespace orchard::localize
