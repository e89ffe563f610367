#pragma once

#include <vector>

#include "absl/status/statusor.h"
#include "server/store/embedded_migrations.h"
#include "server/store/sqlite_db.h"

namespace orchard::store {

// Applies every migration newer than PRAGMA user_version, each in its own
// BEGIN IMMEDIATE transaction together with the user_version bump. Returns
// the resulting schema version. Fails if the database is newer than the binary.
absl::StatusOr<int> ApplyMigrations(SqliteDb& db, const std::vector<Migration>& migrations);

absl::StatusOr<int> SchemaVersion(SqliteDb& db);

}  // namespace orchard::store
