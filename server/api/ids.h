#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace orchard::api {

// Public ids are a letter and the row id: S12 (session), J7 (job), F3 (fruit),
// I5 (identity), T2 (token), U4 (upload, resource name "uploads/U4").
std::string FormatId(char prefix, int64_t id);
// Accepts "S12" (and a bare "12"); InvalidArgument naming `what` otherwise.
absl::StatusOr<int64_t> ParseId(char prefix, absl::string_view text, absl::string_view what);

std::string UploadName(int64_t id);
absl::StatusOr<int64_t> ParseUploadName(absl::string_view name);

absl::Status ValidateOrchardName(absl::string_view name);
absl::Status ValidateDate(absl::string_view date);
absl::Status ValidateRowName(absl::string_view row);
// A tree id: 1-64 characters of [A-Za-z0-9._-].
absl::Status ValidateTreeId(absl::string_view id);
absl::Status ValidateFileName(absl::string_view file_name);

}  // namespace orchard::api
