#pragma once

#include <cstdint>
#include <string>

#include "absl/status/statusor.h"

namespace orchard::integration {

// Opens `db_path` read-only (sqlite3 C API) and runs `sql`, a query with one
// integer result, binding `text_param` to ?1 when non-empty.
absl::StatusOr<int64_t> QueryInt(const std::string& db_path, const std::string& sql,
                                 const std::string& text_param = "");

}  // namespace orchard::integration
