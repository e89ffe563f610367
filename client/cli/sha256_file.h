#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "absl/status/statusor.h"

namespace orchard::cli {

// Called with the number of bytes hashed so far.
using HashProgress = std::function<void(int64_t bytes_done)>;

// Lower-case hex SHA-256 of a file, read in fixed-size blocks (never whole).
absl::StatusOr<std::string> Sha256File(const std::string& path,
                                       const HashProgress& progress = nullptr);

// Lower-case hex SHA-256 of a byte string.
std::string Sha256Hex(const std::string& bytes);

}  // namespace orchard::cli
