#include "tests/integration/sqlite_probe.h"

#include <sqlite3.h>

namespace orchard::integration {

absl::StatusOr<int64_t> QueryInt(const std::string& db_path, const std::string& sql,
                                 const std::string& text_param) {
  sqlite3* db = nullptr;
  if (sqlite3_open_v2(db_path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr) != SQLITE_OK) {
    std::string message = db != nullptr ? sqlite3_errmsg(db) : "out of memory";
    sqlite3_close(db);
    return absl::NotFoundError("cannot open " + db_path + ": " + message);
  }
  sqlite3_busy_timeout(db, 5000);
  sqlite3_stmt* stmt = nullptr;
  absl::StatusOr<int64_t> result = absl::InternalError("no row");
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt, nullptr) != SQLITE_OK) {
    result = absl::InvalidArgumentError(std::string("prepare: ") + sqlite3_errmsg(db));
  } else {
    if (!text_param.empty()) {
      sqlite3_bind_text(stmt, 1, text_param.c_str(), -1, SQLITE_TRANSIENT);
    }
    const int rc = sqlite3_step(stmt);
    if (rc == SQLITE_ROW) {
      result = static_cast<int64_t>(sqlite3_column_int64(stmt, 0));
    } else if (rc != SQLITE_DONE) {
      result = absl::InternalError(std::string("step: ") + sqlite3_errmsg(db));
    }
  }
  sqlite3_finalize(stmt);
  sqlite3_close(db);
  return result;
}

}  // namespace orchard::integration
