#pragma once

#include <string>

#include "orchard/v1/token.pb.h"
#include "server/api/principal.h"
#include "server/store/records.h"

namespace orchard::api {

// A new random bearer secret ("orch_" + 48 hex digits).
std::string GenerateTokenSecret();
// What the store keeps instead of the secret.
std::string HashTokenSecret(const std::string& secret);

v1::Role ToProto(store::Role r);
store::Role FromProto(v1::Role r);

}  // namespace orchard::api
