#pragma once

#include <string>

#include "absl/status/status.h"

namespace orchard::api {

// The HTTP status for a canonical status code, 1:1 with the google.rpc mapping
// (google/rpc/code.proto): OK 200, INVALID_ARGUMENT/FAILED_PRECONDITION/
// OUT_OF_RANGE 400, UNAUTHENTICATED 401, PERMISSION_DENIED 403, NOT_FOUND 404,
// ABORTED/ALREADY_EXISTS 409, RESOURCE_EXHAUSTED 429, CANCELLED 499,
// UNKNOWN/INTERNAL/DATA_LOSS 500, UNIMPLEMENTED 501, UNAVAILABLE 503,
// DEADLINE_EXCEEDED 504. Codes outside the canonical set map to 500.
int HttpStatusFromCode(absl::StatusCode code);

// `status` with an HTTP status of its own, for transport errors that have no
// canonical code of their own (405, 413, 415): carried as a payload, read by
// HttpStatusOf.
absl::Status WithHttpStatus(absl::Status status, int http_status);

// The HTTP status to answer `status` with: its WithHttpStatus override, else
// HttpStatusFromCode(status.code()).
int HttpStatusOf(const absl::Status& status);

// The JSON error body for `status`:
//   {"error":{"code":404,"status":"NOT_FOUND","message":"..."}}
// `code` is HttpStatusOf(status), `status` the canonical code's name.
std::string ErrorBody(const absl::Status& status);

}  // namespace orchard::api
