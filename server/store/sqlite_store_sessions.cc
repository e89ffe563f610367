// Bags, uploads and sessions of the SQLite store.
#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/store/sqlite_store.h"

namespace orchard::store {
namespace {

constexpr char kUploadColumns[] =
    "u.id, u.orchard_id, o.name, u.file_name, u.size_bytes, u.sha256, u.committed_size, "
    "u.state, u.bag_id FROM uploads u JOIN orchards o ON o.id = u.orchard_id";

UploadRecord ReadUploadRow(const Statement& st) {
  UploadRecord u;
  u.id = st.Int(0);
  u.orchard_id = st.Int(1);
  u.orchard = st.Text(2);
  u.file_name = st.Text(3);
  u.size_bytes = st.Int(4);
  u.sha256 = st.Text(5);
  u.committed_size = st.Int(6);
  u.complete = st.Text(7) == "complete";
  if (!st.IsNull(8)) u.bag_id = st.Int(8);
  return u;
}

absl::StatusOr<UploadRecord> QueryUpload(SqliteDb& db, int64_t id) {
  ORCHARD_ASSIGN_OR_RETURN(Statement st,
                           db.Prepare(absl::StrCat("SELECT ", kUploadColumns, " WHERE u.id = ?")));
  st.Bind(1, id);
  ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return absl::NotFoundError(absl::StrCat("upload ", id, " not found"));
  return ReadUploadRow(st);
}

constexpr char kSessionColumns[] =
    "s.id, s.orchard_id, o.name, s.date, s.row_name, s.state, s.create_time, "
    "(SELECT COUNT(*) FROM fruits f WHERE f.session_id = s.id), "
    "(SELECT COALESCE(MAX(j.id), 0) FROM jobs j WHERE j.session_id = s.id AND j.kind = "
    "'localize'), "
    // The localization job's GPS georeference (server/jobs/localize_job.cc), NULL without one.
    "json_extract(s.summary_json, '$.georeference.origin.lat'), "
    "json_extract(s.summary_json, '$.georeference.origin.lon'), "
    "json_extract(s.summary_json, '$.georeference.origin.alt_m'), "
    "json_extract(s.summary_json, '$.georeference.enu_from_map.yaw_rad'), "
    "json_extract(s.summary_json, '$.georeference.enu_from_map.translation_m[0]'), "
    "json_extract(s.summary_json, '$.georeference.enu_from_map.translation_m[1]'), "
    "json_extract(s.summary_json, '$.georeference.enu_from_map.translation_m[2]'), "
    "json_extract(s.summary_json, '$.georeference.rms_m'), "
    "json_extract(s.summary_json, '$.georeference.fixes'), "
    "json_extract(s.summary_json, '$.georeference.inliers') "
    "FROM sessions s JOIN orchards o ON o.id = s.orchard_id";

SessionRecord ReadSessionRow(const Statement& st) {
  SessionRecord s;
  s.id = st.Int(0);
  s.orchard_id = st.Int(1);
  s.orchard = st.Text(2);
  s.date = st.Text(3);
  s.row = st.Text(4);
  s.state = SessionStateFromString(st.Text(5)).value_or(SessionState::kFailed);
  s.create_time_ms = st.Int(6);
  s.fruit_count = st.Int(7);
  s.latest_job_id = st.Int(8);
  bool complete = true;
  for (int c = 9; c < 19; ++c) complete = complete && !st.IsNull(c);
  if (complete) {
    s.georeference =
        SessionGeoreference{st.Real(9),  st.Real(10), st.Real(11), st.Real(12), st.Real(13),
                            st.Real(14), st.Real(15), st.Real(16), st.Int(17),  st.Int(18)};
  }
  return s;
}

absl::Status ReadSessionBags(SqliteDb& db, SessionRecord& s) {
  ORCHARD_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare("SELECT b.id, b.sha256, b.size_bytes, b.path, sb.file_name FROM session_bags sb "
                 "JOIN bags b ON b.id = sb.bag_id WHERE sb.session_id = ? ORDER BY sb.position"));
  st.Bind(1, s.id);
  while (true) {
    ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) break;
    s.bags.push_back(BagRecord{st.Int(0), st.Text(1), st.Int(2), st.Text(3), st.Text(4)});
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::optional<BagRecord>> SqliteStore::FindBag(const std::string& sha256) {
  using Out = absl::StatusOr<std::optional<BagRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st, db.Prepare("SELECT id, sha256, size_bytes, path FROM bags WHERE sha256 = ?"));
    st.Bind(1, sha256);
    ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return std::optional<BagRecord>();
    return std::optional<BagRecord>(BagRecord{st.Int(0), st.Text(1), st.Int(2), st.Text(3), ""});
  });
}

absl::StatusOr<UploadRecord> SqliteStore::CreateUpload(const UploadRecord& u) {
  return WithWriter<absl::StatusOr<UploadRecord>>(
      [&](SqliteDb& db) -> absl::StatusOr<UploadRecord> {
        ORCHARD_ASSIGN_OR_RETURN(
            Statement st,
            db.Prepare("INSERT INTO uploads (orchard_id, file_name, size_bytes, sha256, "
                       "committed_size, state, bag_id, create_time, update_time) "
                       "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"));
        int64_t now = NowMs();
        st.Bind(1, u.orchard_id).Bind(2, u.file_name).Bind(3, u.size_bytes).Bind(4, u.sha256);
        st.Bind(5, u.committed_size).Bind(6, u.complete ? "complete" : "open");
        if (u.bag_id) {
          st.Bind(7, *u.bag_id);
        } else {
          st.BindNull(7);
        }
        st.Bind(8, now).Bind(9, now);
        ORCHARD_RETURN_IF_ERROR(st.Run());
        return QueryUpload(db, db.LastInsertId());
      });
}

absl::StatusOr<std::optional<UploadRecord>> SqliteStore::FindOpenUpload(int64_t orchard_id,
                                                                        const std::string& sha256,
                                                                        int64_t size_bytes) {
  using Out = absl::StatusOr<std::optional<UploadRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare(absl::StrCat("SELECT ", kUploadColumns,
                                " WHERE u.orchard_id = ? AND u.sha256 = ? AND u.size_bytes = ? "
                                "AND u.state = 'open' ORDER BY u.id DESC LIMIT 1")));
    st.Bind(1, orchard_id).Bind(2, sha256).Bind(3, size_bytes);
    ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
    if (!row) return std::optional<UploadRecord>();
    return std::optional<UploadRecord>(ReadUploadRow(st));
  });
}

absl::StatusOr<UploadRecord> SqliteStore::GetUpload(int64_t id) {
  return WithReader<absl::StatusOr<UploadRecord>>(
      [&](SqliteDb& db) { return QueryUpload(db, id); });
}

absl::Status SqliteStore::SetUploadCommitted(int64_t id, int64_t committed_size) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare("UPDATE uploads SET committed_size = ?, update_time = ? WHERE id = ? "
                   "AND state = 'open'"));
    st.Bind(1, committed_size).Bind(2, NowMs()).Bind(3, id);
    ORCHARD_RETURN_IF_ERROR(st.Run());
    if (db.Changes() == 0) {
      return absl::FailedPreconditionError(absl::StrCat("upload ", id, " is not open"));
    }
    return absl::OkStatus();
  });
}

absl::StatusOr<UploadRecord> SqliteStore::CompleteUpload(int64_t id, const BagRecord& bag) {
  return WithWriter<absl::StatusOr<UploadRecord>>(
      [&](SqliteDb& db) -> absl::StatusOr<UploadRecord> {
        absl::Status s = InTransaction(db, [&]() -> absl::Status {
          ORCHARD_ASSIGN_OR_RETURN(
              Statement ins, db.Prepare("INSERT INTO bags (sha256, size_bytes, path, create_time) "
                                        "VALUES (?, ?, ?, ?) ON CONFLICT (sha256) DO NOTHING"));
          ins.Bind(1, bag.sha256).Bind(2, bag.size_bytes).Bind(3, bag.path).Bind(4, NowMs());
          ORCHARD_RETURN_IF_ERROR(ins.Run());
          ORCHARD_ASSIGN_OR_RETURN(
              Statement up,
              db.Prepare("UPDATE uploads SET state = 'complete', committed_size = size_bytes, "
                         "bag_id = (SELECT id FROM bags WHERE sha256 = ?), update_time = ? "
                         "WHERE id = ?"));
          up.Bind(1, bag.sha256).Bind(2, NowMs()).Bind(3, id);
          ORCHARD_RETURN_IF_ERROR(up.Run());
          if (db.Changes() == 0) return absl::NotFoundError(absl::StrCat("upload ", id));
          return absl::OkStatus();
        });
        if (!s.ok()) return s;
        return QueryUpload(db, id);
      });
}

absl::StatusOr<SessionRecord> SqliteStore::ReadSession(SqliteDb& db, int64_t id) {
  ORCHARD_ASSIGN_OR_RETURN(Statement st,
                           db.Prepare(absl::StrCat("SELECT ", kSessionColumns, " WHERE s.id = ?")));
  st.Bind(1, id);
  ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return absl::NotFoundError(absl::StrCat("session S", id, " not found"));
  SessionRecord s = ReadSessionRow(st);
  ORCHARD_RETURN_IF_ERROR(ReadSessionBags(db, s));
  return s;
}

absl::StatusOr<std::pair<SessionRecord, JobRecord>> SqliteStore::CreateSessionWithJob(
    int64_t orchard_id, const std::string& date, const std::string& row,
    const std::vector<std::pair<int64_t, std::string>>& bags_with_names,
    const std::string& job_params_json) {
  using Out = absl::StatusOr<std::pair<SessionRecord, JobRecord>>;
  return WithWriter<Out>([&](SqliteDb& db) -> Out {
    int64_t session_id = 0, job_id = 0;
    absl::Status s = InTransaction(db, [&]() -> absl::Status {
      int64_t now = NowMs();
      ORCHARD_ASSIGN_OR_RETURN(
          Statement ins,
          db.Prepare("INSERT INTO sessions (orchard_id, date, row_name, state, create_time) "
                     "VALUES (?, ?, ?, 'queued', ?)"));
      ins.Bind(1, orchard_id).Bind(2, date).Bind(3, row).Bind(4, now);
      ORCHARD_RETURN_IF_ERROR(ins.Run());
      session_id = db.LastInsertId();
      int position = 0;
      for (const auto& [bag_id, name] : bags_with_names) {
        ORCHARD_ASSIGN_OR_RETURN(
            Statement sb, db.Prepare("INSERT INTO session_bags (session_id, bag_id, file_name, "
                                     "position) VALUES (?, ?, ?, ?) ON CONFLICT DO NOTHING"));
        sb.Bind(1, session_id).Bind(2, bag_id).Bind(3, name).Bind(4, position++);
        ORCHARD_RETURN_IF_ERROR(sb.Run());
      }
      if (!row.empty()) {
        ORCHARD_ASSIGN_OR_RETURN(
            Statement r, db.Prepare("INSERT INTO orchard_rows (orchard_id, name) VALUES (?, ?) "
                                    "ON CONFLICT DO NOTHING"));
        r.Bind(1, orchard_id).Bind(2, row);
        ORCHARD_RETURN_IF_ERROR(r.Run());
      }
      ORCHARD_ASSIGN_OR_RETURN(
          Statement job,
          db.Prepare("INSERT INTO jobs (kind, orchard_id, session_id, state, params_json, "
                     "create_time, stage, message) VALUES ('localize', ?, ?, 'queued', ?, ?, "
                     "'queued', ?)"));
      job.Bind(1, orchard_id)
          .Bind(2, session_id)
          .Bind(3, job_params_json)
          .Bind(4, now)
          .Bind(5, kJobWaitingForAWorker);
      ORCHARD_RETURN_IF_ERROR(job.Run());
      job_id = db.LastInsertId();
      return absl::OkStatus();
    });
    if (!s.ok()) return s;
    ORCHARD_ASSIGN_OR_RETURN(SessionRecord session, ReadSession(db, session_id));
    ORCHARD_ASSIGN_OR_RETURN(JobRecord job, ReadJob(db, job_id));
    return std::make_pair(std::move(session), std::move(job));
  });
}

absl::StatusOr<SessionRecord> SqliteStore::GetSession(int64_t id) {
  return WithReader<absl::StatusOr<SessionRecord>>(
      [&](SqliteDb& db) { return ReadSession(db, id); });
}

absl::StatusOr<std::vector<SessionRecord>> SqliteStore::ListSessions(
    std::optional<int64_t> orchard_id, const std::vector<std::string>& scope,
    const PageSpec& page) {
  using Out = absl::StatusOr<std::vector<SessionRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    std::string sql = absl::StrCat("SELECT ", kSessionColumns, " WHERE s.id > ?");
    if (orchard_id) sql += " AND s.orchard_id = ?";
    sql += InFilter("o.name", scope.size());
    sql += " ORDER BY s.id LIMIT ?";
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare(sql));
    int i = 1;
    st.Bind(i++, page.after_id);
    if (orchard_id) st.Bind(i++, *orchard_id);
    for (const std::string& s : scope) st.Bind(i++, s);
    st.Bind(i, page.limit);
    std::vector<SessionRecord> out;
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      out.push_back(ReadSessionRow(st));
    }
    for (SessionRecord& s : out) ORCHARD_RETURN_IF_ERROR(ReadSessionBags(db, s));
    return out;
  });
}

absl::Status SqliteStore::DeleteSession(int64_t id) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    return InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(
          Statement busy, db.Prepare("SELECT COUNT(*) FROM jobs WHERE session_id = ? AND state "
                                     "IN ('queued', 'running')"));
      busy.Bind(1, id);
      ORCHARD_RETURN_IF_ERROR(busy.Step().status());
      if (busy.Int(0) > 0) {
        return absl::FailedPreconditionError(
            absl::StrCat("session S", id, " has a queued or running job; cancel it first"));
      }
      ORCHARD_ASSIGN_OR_RETURN(Statement del, db.Prepare("DELETE FROM sessions WHERE id = ?"));
      del.Bind(1, id);
      ORCHARD_RETURN_IF_ERROR(del.Run());
      if (db.Changes() == 0) return absl::NotFoundError(absl::StrCat("session S", id));
      return absl::OkStatus();
    });
  });
}

absl::Status SqliteStore::SetSessionState(int64_t id, SessionState state) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    ORCHARD_ASSIGN_OR_RETURN(Statement st,
                             db.Prepare("UPDATE sessions SET state = ? WHERE id = ?"));
    st.Bind(1, ToString(state)).Bind(2, id);
    return st.Run();
  });
}

}  // namespace orchard::store
