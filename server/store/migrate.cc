#include "server/store/migrate.h"

#include "absl/strings/str_cat.h"

namespace orchard::store {

absl::StatusOr<int> SchemaVersion(SqliteDb& db) {
  absl::StatusOr<Statement> st = db.Prepare("PRAGMA user_version");
  if (!st.ok()) return st.status();
  absl::StatusOr<bool> row = st->Step();
  if (!row.ok()) return row.status();
  return static_cast<int>(st->Int(0));
}

absl::StatusOr<int> ApplyMigrations(SqliteDb& db, const std::vector<Migration>& migrations) {
  absl::StatusOr<int> current = SchemaVersion(db);
  if (!current.ok()) return current.status();
  int latest = migrations.empty() ? 0 : migrations.back().version;
  if (*current > latest) {
    return absl::FailedPreconditionError(absl::StrCat("database schema version ", *current,
                                                      " is newer than this binary's ", latest,
                                                      "; upgrade orchardd"));
  }
  for (const Migration& m : migrations) {
    if (m.version <= *current) continue;
    absl::Status s = InTransaction(db, [&]() -> absl::Status {
      if (absl::Status e = db.Exec(m.sql); !e.ok()) return e;
      return db.Exec(absl::StrCat("PRAGMA user_version = ", m.version));
    });
    if (!s.ok()) {
      return absl::Status(s.code(), absl::StrCat("migration ", m.name, " failed: ", s.message()));
    }
    *current = m.version;
  }
  return *current;
}

}  // namespace orchard::store
