#include "server/store/sqlite_store.h"

#include <chrono>

#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/store/migrate.h"

namespace orchard::store {

int64_t NowMs() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

absl::StatusOr<std::unique_ptr<SqliteStore>> SqliteStore::Open(const std::string& path,
                                                               int readers) {
  ORCHARD_ASSIGN_OR_RETURN(SqliteDb writer, SqliteDb::Open(path));
  ORCHARD_ASSIGN_OR_RETURN(int version, ApplyMigrations(writer, EmbeddedMigrations()));
  std::vector<SqliteDb> pool;
  for (int i = 0; i < readers; ++i) {
    ORCHARD_ASSIGN_OR_RETURN(SqliteDb r, SqliteDb::Open(path));
    pool.push_back(std::move(r));
  }
  return std::unique_ptr<SqliteStore>(new SqliteStore(std::move(writer), std::move(pool), version));
}

SqliteStore::SqliteStore(SqliteDb writer, std::vector<SqliteDb> readers, int schema_version)
    : writer_(std::move(writer)), readers_(std::move(readers)), schema_version_(schema_version) {}

namespace {

constexpr char kOrchardColumns[] =
    "o.id, o.name, o.create_time, "
    "(SELECT COUNT(*) FROM sessions s WHERE s.orchard_id = o.id), "
    "(SELECT COUNT(*) FROM trees t WHERE t.orchard_id = o.id)";

OrchardRecord ReadOrchardRow(const Statement& st) {
  OrchardRecord o;
  o.id = st.Int(0);
  o.name = st.Text(1);
  o.create_time_ms = st.Int(2);
  o.session_count = static_cast<int32_t>(st.Int(3));
  o.tree_count = static_cast<int32_t>(st.Int(4));
  return o;
}

absl::StatusOr<OrchardRecord> QueryOrchard(SqliteDb& db, const std::string& name) {
  ORCHARD_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare(absl::StrCat("SELECT ", kOrchardColumns, " FROM orchards o WHERE o.name = ?")));
  st.Bind(1, name);
  ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return absl::NotFoundError(absl::StrCat("orchard '", name, "' not found"));
  return ReadOrchardRow(st);
}

TokenRecord ReadTokenRow(const Statement& st) {
  TokenRecord t;
  t.id = st.Int(0);
  t.name = st.Text(1);
  t.hash = st.Text(2);
  t.role = RoleFromString(st.Text(3)).value_or(Role::kViewer);
  t.orchard = st.Text(4);
  t.create_time_ms = st.Int(5);
  return t;
}

}  // namespace

absl::StatusOr<OrchardRecord> SqliteStore::CreateOrchard(const std::string& name) {
  return WithWriter<absl::StatusOr<OrchardRecord>>(
      [&](SqliteDb& db) -> absl::StatusOr<OrchardRecord> {
        ORCHARD_ASSIGN_OR_RETURN(
            Statement st, db.Prepare("INSERT INTO orchards (name, create_time) VALUES (?, ?) "
                                     "ON CONFLICT (name) DO NOTHING"));
        st.Bind(1, name).Bind(2, NowMs());
        ORCHARD_RETURN_IF_ERROR(st.Run());
        if (db.Changes() == 0) {
          return absl::AlreadyExistsError(absl::StrCat("orchard '", name, "' already exists"));
        }
        return QueryOrchard(db, name);
      });
}

absl::StatusOr<OrchardRecord> SqliteStore::GetOrchard(const std::string& name) {
  return WithReader<absl::StatusOr<OrchardRecord>>(
      [&](SqliteDb& db) { return QueryOrchard(db, name); });
}

absl::StatusOr<std::vector<OrchardRecord>> SqliteStore::ListOrchards(
    const PageSpec& page, const std::vector<std::string>& scope) {
  using Out = absl::StatusOr<std::vector<OrchardRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    std::string sql = absl::StrCat("SELECT ", kOrchardColumns, " FROM orchards o WHERE o.id > ?");
    sql += InFilter("o.name", scope.size());
    sql += " ORDER BY o.id LIMIT ?";
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare(sql));
    int i = 1;
    st.Bind(i++, page.after_id);
    for (const std::string& s : scope) st.Bind(i++, s);
    st.Bind(i, page.limit);
    return CollectRows(st, ReadOrchardRow);
  });
}

absl::StatusOr<TokenRecord> SqliteStore::CreateToken(const TokenRecord& t) {
  return WithWriter<absl::StatusOr<TokenRecord>>([&](SqliteDb& db) -> absl::StatusOr<TokenRecord> {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st, db.Prepare("INSERT INTO tokens (name, hash, role, orchard, create_time) "
                                 "VALUES (?, ?, ?, ?, ?)"));
    TokenRecord out = t;
    out.create_time_ms = NowMs();
    st.Bind(1, t.name).Bind(2, t.hash).Bind(3, ToString(t.role)).Bind(4, t.orchard);
    st.Bind(5, out.create_time_ms);
    ORCHARD_RETURN_IF_ERROR(st.Run());
    out.id = db.LastInsertId();
    return out;
  });
}

absl::StatusOr<std::optional<TokenRecord>> SqliteStore::FindTokenByHash(const std::string& hash) {
  using Out = absl::StatusOr<std::optional<TokenRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare("SELECT id, name, hash, role, orchard, create_time FROM tokens WHERE hash = ?"));
    st.Bind(1, hash);
    ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return std::optional<TokenRecord>();
    return std::optional<TokenRecord>(ReadTokenRow(st));
  });
}

absl::StatusOr<std::vector<TokenRecord>> SqliteStore::ListTokens() {
  using Out = absl::StatusOr<std::vector<TokenRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare("SELECT id, name, hash, role, orchard, create_time FROM tokens ORDER BY id"));
    return CollectRows(st, ReadTokenRow);
  });
}

absl::Status SqliteStore::DeleteToken(int64_t id) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare("DELETE FROM tokens WHERE id = ?"));
    st.Bind(1, id);
    ORCHARD_RETURN_IF_ERROR(st.Run());
    if (db.Changes() == 0) return absl::NotFoundError(absl::StrCat("token ", id, " not found"));
    return absl::OkStatus();
  });
}

absl::StatusOr<int64_t> SqliteStore::CountTokens() {
  return WithReader<absl::StatusOr<int64_t>>([&](SqliteDb& db) -> absl::StatusOr<int64_t> {
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare("SELECT COUNT(*) FROM tokens"));
    ORCHARD_RETURN_IF_ERROR(st.Step().status());
    return st.Int(0);
  });
}

}  // namespace orchard::store
