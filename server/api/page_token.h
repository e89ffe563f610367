#pragma once

#include <cstdint>
#include <string>
#include "absl/strings/string_view.h"

#include "absl/status/statusor.h"

namespace orchard::api {

// AIP-158 page tokens: opaque to clients, bound to the request that made them
// (a fingerprint of its filters), carrying the last id returned.
std::string EncodePageToken(absl::string_view fingerprint, int64_t last_id);
// The id to continue after (0 for an empty token); InvalidArgument for a token
// that is malformed or was made for a different request.
absl::StatusOr<int64_t> DecodePageToken(absl::string_view token, absl::string_view fingerprint);

// page_size 0 means `default_size`; negative is InvalidArgument; larger than
// `max_size` is clamped.
absl::StatusOr<int> PageSize(int requested, int default_size, int max_size);

}  // namespace orchard::api
