#pragma once

#include <string>

#include "absl/status/statusor.h"
#include "google/protobuf/struct.pb.h"

namespace orchard::api {

// The stored form (jobs.params_json) of a job's options: a flat JSON object
// whose keys are option names ("segmentation.backend") and whose values are
// scalars or lists. Keys are not checked against the known options here (the
// job does that when it starts); INVALID_ARGUMENT naming the key for an empty
// or overlong key, a nested object or a non-finite number, or when the whole
// object is larger than 64 KiB.
absl::StatusOr<std::string> JobParametersToJson(const google::protobuf::Struct& parameters);

}  // namespace orchard::api
