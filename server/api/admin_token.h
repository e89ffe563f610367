#pragma once

#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "server/store/store.h"

namespace orchard::api {

// On a store with no tokens: creates an admin token, writes its secret to
// DATA_DIR/admin.token (mode 0600) and returns it (to be printed once).
// Otherwise returns nullopt.
absl::StatusOr<std::optional<std::string>> EnsureAdminToken(store::Store* store,
                                                            const std::string& data_dir);

}  // namespace orchard::api
