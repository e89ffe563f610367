#pragma once

#include <string>

#include "absl/status/status.h"
#include "orchard/v1/token.pb.h"

namespace orchard::api {

// Who is calling: the authenticated token's role and orchard scope.
struct Principal {
  std::string token_id;
  v1::Role role = v1::ROLE_UNSPECIFIED;
  // Empty: every orchard.
  std::string orchard_scope;
};

// PERMISSION_DENIED unless `p` has at least `needed` and, when `orchard` is
// non-empty, the orchard is in its scope.
absl::Status Authorize(const Principal& p, v1::Role needed, const std::string& orchard);

}  // namespace orchard::api
