// The persistent job queue of the SQLite store.
#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/store/sqlite_store.h"

namespace orchard::store {
namespace {

constexpr char kJobColumns[] =
    "j.id, j.kind, j.state, j.orchard_id, o.name, j.session_id, j.stage, j.fraction, j.message, "
    "j.error_code, j.error_message, j.result_json, j.params_json, j.attempts, "
    "j.cancel_requested, j.create_time, j.start_time, j.end_time, "
    "(SELECT MIN(r.id) FROM jobs r WHERE r.orchard_id = j.orchard_id AND r.id < j.id AND "
    "r.state IN ('queued', 'running')) "
    "FROM jobs j JOIN orchards o ON o.id = j.orchard_id";

JobRecord ReadJobRow(const Statement& st) {
  JobRecord j;
  j.id = st.Int(0);
  j.kind = JobKindFromString(st.Text(1)).value_or(JobKind::kLocalize);
  j.state = JobStateFromString(st.Text(2)).value_or(JobState::kFailed);
  j.orchard_id = st.Int(3);
  j.orchard = st.Text(4);
  if (!st.IsNull(5)) j.session_id = st.Int(5);
  j.stage = st.Text(6);
  j.fraction = st.Real(7);
  j.message = st.Text(8);
  j.error_code = static_cast<int>(st.Int(9));
  j.error_message = st.Text(10);
  j.result_json = st.Text(11);
  j.params_json = st.Text(12);
  j.attempts = static_cast<int>(st.Int(13));
  j.cancel_requested = st.Int(14) != 0;
  j.create_time_ms = st.Int(15);
  j.start_time_ms = st.Int(16);
  j.end_time_ms = st.Int(17);
  // A queued job waits for a worker, or for its orchard's earlier jobs (ClaimNextJob).
  if (j.state == JobState::kQueued && j.message == kJobWaitingForAWorker && !st.IsNull(18)) {
    j.message =
        absl::StrCat("waiting for J", st.Int(18), ", an earlier job of orchard ", j.orchard);
  }
  return j;
}

absl::Status SetSessionOfJob(SqliteDb& db, int64_t job_id, const char* state) {
  ORCHARD_ASSIGN_OR_RETURN(
      Statement st,
      db.Prepare("UPDATE sessions SET state = ? WHERE id = (SELECT session_id FROM jobs WHERE id "
                 "= ? AND kind = 'localize')"));
  st.Bind(1, state).Bind(2, job_id);
  return st.Run();
}

}  // namespace

absl::StatusOr<JobRecord> SqliteStore::ReadJob(SqliteDb& db, int64_t id) {
  ORCHARD_ASSIGN_OR_RETURN(Statement st,
                           db.Prepare(absl::StrCat("SELECT ", kJobColumns, " WHERE j.id = ?")));
  st.Bind(1, id);
  ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return absl::NotFoundError(absl::StrCat("job J", id, " not found"));
  return ReadJobRow(st);
}

absl::StatusOr<JobRecord> SqliteStore::GetJob(int64_t id) {
  return WithReader<absl::StatusOr<JobRecord>>([&](SqliteDb& db) { return ReadJob(db, id); });
}

absl::StatusOr<std::vector<JobRecord>> SqliteStore::ListJobs(const JobFilter& f,
                                                             const PageSpec& page) {
  using Out = absl::StatusOr<std::vector<JobRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    std::string sql = absl::StrCat("SELECT ", kJobColumns, " WHERE j.id > ?");
    if (f.orchard_id) sql += " AND j.orchard_id = ?";
    if (f.session_id) sql += " AND j.session_id = ?";
    if (f.state) sql += " AND j.state = ?";
    sql += InFilter("o.name", f.orchard_scope.size());
    sql += " ORDER BY j.id LIMIT ?";
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare(sql));
    int i = 1;
    st.Bind(i++, page.after_id);
    if (f.orchard_id) st.Bind(i++, *f.orchard_id);
    if (f.session_id) st.Bind(i++, *f.session_id);
    if (f.state) st.Bind(i++, ToString(*f.state));
    for (const std::string& s : f.orchard_scope) st.Bind(i++, s);
    st.Bind(i, page.limit);
    return CollectRows(st, ReadJobRow);
  });
}

absl::StatusOr<JobRecord> SqliteStore::RequestCancel(int64_t id) {
  return WithWriter<absl::StatusOr<JobRecord>>([&](SqliteDb& db) -> absl::StatusOr<JobRecord> {
    absl::Status s = InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(JobRecord job, ReadJob(db, id));
      if (IsTerminal(job.state)) return absl::OkStatus();
      if (job.state == JobState::kQueued) {
        ORCHARD_ASSIGN_OR_RETURN(
            Statement st,
            db.Prepare("UPDATE jobs SET state = 'cancelled', cancel_requested = 1, end_time = ?, "
                       "error_code = 1, error_message = 'cancelled before it started', "
                       "message = 'cancelled' WHERE id = ?"));
        st.Bind(1, NowMs()).Bind(2, id);
        ORCHARD_RETURN_IF_ERROR(st.Run());
        return SetSessionOfJob(db, id, "failed");
      }
      ORCHARD_ASSIGN_OR_RETURN(
          Statement st,
          db.Prepare("UPDATE jobs SET cancel_requested = 1, message = 'cancellation requested' "
                     "WHERE id = ?"));
      st.Bind(1, id);
      return st.Run();
    });
    if (!s.ok()) return s;
    return ReadJob(db, id);
  });
}

absl::StatusOr<std::optional<JobRecord>> SqliteStore::ClaimNextJob(const std::string& owner,
                                                                   int64_t lease_until_ms) {
  using Out = absl::StatusOr<std::optional<JobRecord>>;
  return WithWriter<Out>([&](SqliteDb& db) -> Out {
    int64_t id = 0;
    absl::Status s = InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(
          Statement st,
          db.Prepare(
              "UPDATE jobs SET state = 'running', lease_owner = ?, lease_expires = ?, "
              "attempts = attempts + 1, start_time = ?, stage = 'starting', "
              "fraction = 0, message = '' WHERE id = (SELECT id FROM jobs AS q WHERE q.state = "
              "'queued' AND NOT EXISTS (SELECT 1 FROM jobs AS r WHERE r.state = 'running' "
              "AND r.orchard_id = q.orchard_id) ORDER BY q.id LIMIT 1) RETURNING id"));
      st.Bind(1, owner).Bind(2, lease_until_ms).Bind(3, NowMs());
      ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) return absl::OkStatus();
      id = st.Int(0);
      ORCHARD_RETURN_IF_ERROR(st.Run());
      return SetSessionOfJob(db, id, "processing");
    });
    if (!s.ok()) return s;
    if (id == 0) return std::optional<JobRecord>();
    ORCHARD_ASSIGN_OR_RETURN(JobRecord job, ReadJob(db, id));
    return std::optional<JobRecord>(std::move(job));
  });
}

absl::Status SqliteStore::RenewLease(int64_t job_id, const std::string& owner,
                                     int64_t lease_until_ms) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare("UPDATE jobs SET lease_expires = ? WHERE id = ? AND lease_owner = ? AND state "
                   "= 'running'"));
    st.Bind(1, lease_until_ms).Bind(2, job_id).Bind(3, owner);
    ORCHARD_RETURN_IF_ERROR(st.Run());
    if (db.Changes() == 0) {
      return absl::AbortedError(absl::StrCat("job J", job_id, " is no longer leased by ", owner));
    }
    return absl::OkStatus();
  });
}

absl::StatusOr<int> SqliteStore::RequeueAbandonedJobs(const std::string& live_owner,
                                                      int64_t now_ms) {
  return WithWriter<absl::StatusOr<int>>([&](SqliteDb& db) -> absl::StatusOr<int> {
    int n = 0;
    absl::Status s = InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(
          Statement sess,
          db.Prepare("UPDATE sessions SET state = 'queued' WHERE id IN (SELECT session_id FROM "
                     "jobs WHERE state = 'running' AND kind = 'localize' AND (lease_owner != ? "
                     "OR lease_expires < ?))"));
      sess.Bind(1, live_owner).Bind(2, now_ms);
      ORCHARD_RETURN_IF_ERROR(sess.Run());
      ORCHARD_ASSIGN_OR_RETURN(
          Statement st,
          db.Prepare("UPDATE jobs SET state = 'queued', lease_owner = '', lease_expires = 0, "
                     "stage = 'queued', fraction = 0, message = 're-queued after an interrupted "
                     "run' WHERE state = 'running' AND (lease_owner != ? OR lease_expires < ?)"));
      st.Bind(1, live_owner).Bind(2, now_ms);
      ORCHARD_RETURN_IF_ERROR(st.Run());
      n = db.Changes();
      return absl::OkStatus();
    });
    if (!s.ok()) return s;
    return n;
  });
}

absl::Status SqliteStore::SetJobProgress(int64_t job_id, const std::string& stage, double fraction,
                                         const std::string& message) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st, db.Prepare("UPDATE jobs SET stage = ?, fraction = ?, message = ? WHERE id = "
                                 "? AND state = 'running'"));
    st.Bind(1, stage).Bind(2, fraction).Bind(3, message).Bind(4, job_id);
    return st.Run();
  });
}

absl::Status SqliteStore::FinishJob(int64_t job_id, JobState state, int error_code,
                                    const std::string& error_message,
                                    const std::string& result_json) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    return InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(
          Statement st,
          db.Prepare("UPDATE jobs SET state = ?, error_code = ?, error_message = ?, result_json = "
                     "?, end_time = ?, lease_owner = '', fraction = CASE WHEN ? = 'succeeded' "
                     "THEN 1 ELSE fraction END, stage = CASE WHEN ? = 'succeeded' THEN 'done' "
                     "ELSE stage END WHERE id = ?"));
      const char* s = ToString(state);
      st.Bind(1, s).Bind(2, error_code).Bind(3, error_message).Bind(4, result_json);
      st.Bind(5, NowMs()).Bind(6, s).Bind(7, s).Bind(8, job_id);
      ORCHARD_RETURN_IF_ERROR(st.Run());
      if (db.Changes() == 0) return absl::NotFoundError(absl::StrCat("job J", job_id));
      if (state == JobState::kSucceeded) return SetSessionOfJob(db, job_id, "done");
      return SetSessionOfJob(db, job_id, "failed");
    });
  });
}

absl::StatusOr<std::vector<std::pair<JobState, int64_t>>> SqliteStore::CountJobsByState() {
  using Out = absl::StatusOr<std::vector<std::pair<JobState, int64_t>>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(Statement st,
                             db.Prepare("SELECT state, COUNT(*) FROM jobs GROUP BY state"));
    std::vector<std::pair<JobState, int64_t>> out;
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      if (auto s = JobStateFromString(st.Text(0))) out.emplace_back(*s, st.Int(1));
    }
    return out;
  });
}

}  // namespace orchard::store

namespace orchard::store {

absl::Status SqliteStore::ReleaseJob(int64_t job_id, const std::string& reason) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    return InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(
          Statement st,
          db.Prepare("UPDATE jobs SET state = 'queued', lease_owner = '', lease_expires = 0, "
                     "stage = 'queued', fraction = 0, message = ? WHERE id = ? AND state = "
                     "'running'"));
      st.Bind(1, reason).Bind(2, job_id);
      ORCHARD_RETURN_IF_ERROR(st.Run());
      return SetSessionOfJob(db, job_id, "queued");
    });
  });
}

}  // namespace orchard::store
