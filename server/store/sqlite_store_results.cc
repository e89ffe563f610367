// Job results and the queries over them (fruits, counts, identities).
#include <map>

#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/store/sqlite_store.h"

namespace orchard::store {
namespace {

absl::Status DeleteSessionResults(SqliteDb& db, int64_t session_id) {
  for (const char* sql :
       {"DELETE FROM bag_topics WHERE session_id = ?", "DELETE FROM fruits WHERE session_id = ?"}) {
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare(sql));
    st.Bind(1, session_id);
    ORCHARD_RETURN_IF_ERROR(st.Run());
  }
  return absl::OkStatus();
}

absl::StatusOr<int64_t> OrchardOfSession(SqliteDb& db, int64_t session_id) {
  ORCHARD_ASSIGN_OR_RETURN(Statement st,
                           db.Prepare("SELECT orchard_id FROM sessions WHERE id = ?"));
  st.Bind(1, session_id);
  ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
  if (!row) return absl::NotFoundError(absl::StrCat("session S", session_id, " not found"));
  return st.Int(0);
}

absl::StatusOr<int64_t> EnsureRow(SqliteDb& db, int64_t orchard_id, const std::string& row) {
  ORCHARD_ASSIGN_OR_RETURN(
      Statement ins,
      db.Prepare("INSERT OR IGNORE INTO orchard_rows (orchard_id, name) VALUES (?, ?)"));
  ins.Bind(1, orchard_id).Bind(2, row);
  ORCHARD_RETURN_IF_ERROR(ins.Run());
  ORCHARD_ASSIGN_OR_RETURN(
      Statement sel, db.Prepare("SELECT id FROM orchard_rows WHERE orchard_id = ? AND name = ?"));
  sel.Bind(1, orchard_id).Bind(2, row);
  ORCHARD_ASSIGN_OR_RETURN(bool found, sel.Step());
  if (!found) return absl::InternalError("orchard row vanished");
  return sel.Int(0);
}

// Tree name -> id for the orchard, after adding the detected trees that are new.
absl::StatusOr<std::map<std::string, int64_t>> ResolveTrees(SqliteDb& db, const LocalizeResult& r) {
  ORCHARD_ASSIGN_OR_RETURN(int64_t orchard_id, OrchardOfSession(db, r.session_id));
  ORCHARD_ASSIGN_OR_RETURN(
      Statement ins, db.Prepare("INSERT OR IGNORE INTO trees (orchard_id, row_id, name, x, y, z, "
                                "source) VALUES (?, ?, ?, ?, ?, ?, 'detected')"));
  for (const DetectedTreeRecord& t : r.detected_trees) {
    ins.Bind(1, orchard_id);
    if (t.row.empty()) {
      ins.BindNull(2);
    } else {
      ORCHARD_ASSIGN_OR_RETURN(int64_t row_id, EnsureRow(db, orchard_id, t.row));
      ins.Bind(2, row_id);
    }
    ins.Bind(3, t.name).Bind(4, t.x).Bind(5, t.y).Bind(6, t.z);
    ORCHARD_RETURN_IF_ERROR(ins.Run());
    ins.Reset();
  }
  ORCHARD_ASSIGN_OR_RETURN(Statement sel,
                           db.Prepare("SELECT name, id FROM trees WHERE orchard_id = ?"));
  sel.Bind(1, orchard_id);
  std::map<std::string, int64_t> ids;
  while (true) {
    ORCHARD_ASSIGN_OR_RETURN(bool row, sel.Step());
    if (!row) break;
    ids[sel.Text(0)] = sel.Int(1);
  }
  return ids;
}

absl::Status InsertFruits(SqliteDb& db, const LocalizeResult& r) {
  ORCHARD_ASSIGN_OR_RETURN(const auto tree_ids, ResolveTrees(db, r));
  ORCHARD_ASSIGN_OR_RETURN(
      Statement fruit,
      db.Prepare("INSERT INTO fruits (session_id, job_id, tree_id, x, y, z, diameter_m, "
                 "diameter_sigma_m, observation_count) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  ORCHARD_ASSIGN_OR_RETURN(Statement size,
                           db.Prepare("INSERT INTO fruit_sizes (fruit_id, session_id, diameter_m, "
                                      "sigma_m, method, points) VALUES (?, ?, ?, ?, ?, ?)"));
  ORCHARD_ASSIGN_OR_RETURN(
      Statement obs,
      db.Prepare("INSERT INTO observations (fruit_id, frame, stamp, box_x0, box_y0, box_x1, "
                 "box_y1, u, v) VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?)"));
  for (const FruitRecord& f : r.fruits) {
    fruit.Bind(1, r.session_id).Bind(2, r.job_id);
    std::optional<int64_t> tree_id = f.tree_id;
    if (!tree_id && !f.tree.empty()) {
      auto it = tree_ids.find(f.tree);
      if (it != tree_ids.end()) tree_id = it->second;
    }
    if (tree_id) {
      fruit.Bind(3, *tree_id);
    } else {
      fruit.BindNull(3);
    }
    fruit.Bind(4, f.x).Bind(5, f.y).Bind(6, f.z).Bind(7, f.diameter_m);
    fruit.Bind(8, f.diameter_sigma_m).Bind(9, f.observation_count);
    ORCHARD_RETURN_IF_ERROR(fruit.Run());
    fruit.Reset();
    int64_t fruit_id = db.LastInsertId();
    if (f.diameter_m) {
      size.Bind(1, fruit_id).Bind(2, r.session_id).Bind(3, f.diameter_m);
      size.Bind(4, f.diameter_sigma_m).Bind(5, f.size_method).Bind(6, f.size_points);
      ORCHARD_RETURN_IF_ERROR(size.Run());
      size.Reset();
    }
    for (const ObservationRecord& o : f.observations) {
      obs.Bind(1, fruit_id).Bind(2, o.frame).Bind(3, o.stamp).Bind(4, o.box_x0);
      obs.Bind(5, o.box_y0).Bind(6, o.box_x1).Bind(7, o.box_y1).Bind(8, o.u).Bind(9, o.v);
      ORCHARD_RETURN_IF_ERROR(obs.Run());
      obs.Reset();
    }
  }
  return absl::OkStatus();
}

absl::Status InsertTopics(SqliteDb& db, const LocalizeResult& r) {
  ORCHARD_ASSIGN_OR_RETURN(
      Statement st, db.Prepare("INSERT INTO bag_topics (session_id, bag_id, topic, type, messages, "
                               "first_stamp, last_stamp) VALUES (?, ?, ?, ?, ?, ?, ?)"));
  for (const BagTopicRecord& t : r.topics) {
    st.Bind(1, r.session_id).Bind(2, t.bag_id).Bind(3, t.topic).Bind(4, t.type);
    st.Bind(5, t.messages).Bind(6, t.first_stamp).Bind(7, t.last_stamp);
    ORCHARD_RETURN_IF_ERROR(st.Run());
    st.Reset();
  }
  return absl::OkStatus();
}

absl::Status FinishLocalize(SqliteDb& db, const LocalizeResult& r) {
  ORCHARD_ASSIGN_OR_RETURN(Statement timings,
                           db.Prepare("INSERT OR REPLACE INTO job_stage_timings (job_id, stage, "
                                      "seconds) VALUES (?, ?, ?)"));
  for (const auto& [stage, seconds] : r.stage_seconds) {
    timings.Bind(1, r.job_id).Bind(2, stage).Bind(3, seconds);
    ORCHARD_RETURN_IF_ERROR(timings.Run());
    timings.Reset();
  }
  ORCHARD_ASSIGN_OR_RETURN(
      Statement session,
      db.Prepare("UPDATE sessions SET state = 'done', summary_json = ? WHERE id = ?"));
  session.Bind(1, r.session_summary_json).Bind(2, r.session_id);
  ORCHARD_RETURN_IF_ERROR(session.Run());
  ORCHARD_ASSIGN_OR_RETURN(
      Statement job,
      db.Prepare("UPDATE jobs SET state = 'succeeded', result_json = ?, end_time = ?, "
                 "lease_owner = '', stage = 'done', fraction = 1, message = 'done', "
                 "error_code = 0, error_message = '' WHERE id = ?"));
  job.Bind(1, r.job_result_json).Bind(2, NowMs()).Bind(3, r.job_id);
  return job.Run();
}

std::string FruitWhere(const FruitFilter& f) {
  std::string w = " WHERE s.orchard_id = ?";
  if (f.session_id) w += " AND f.session_id = ?";
  if (f.tree) w += " AND t.name = ?";
  return w;
}

int BindFruitFilter(Statement& st, const FruitFilter& f, int i) {
  st.Bind(i++, f.orchard_id);
  if (f.session_id) st.Bind(i++, *f.session_id);
  if (f.tree) st.Bind(i++, *f.tree);
  return i;
}

constexpr char kFruitFrom[] =
    " FROM fruits f JOIN sessions s ON s.id = f.session_id LEFT JOIN trees t ON t.id = "
    "f.tree_id LEFT JOIN identity_members m ON m.fruit_id = f.id";

}  // namespace

absl::Status SqliteStore::StoreLocalizeResult(const LocalizeResult& r) {
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    return InTransaction(db, [&]() -> absl::Status {
      ORCHARD_RETURN_IF_ERROR(DeleteSessionResults(db, r.session_id));
      ORCHARD_RETURN_IF_ERROR(InsertTopics(db, r));
      ORCHARD_RETURN_IF_ERROR(InsertFruits(db, r));
      return FinishLocalize(db, r);
    });
  });
}

absl::StatusOr<std::vector<BagTopicRecord>> SqliteStore::ListBagTopics(int64_t session_id) {
  using Out = absl::StatusOr<std::vector<BagTopicRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare("SELECT bag_id, topic, type, messages, first_stamp, last_stamp FROM "
                   "bag_topics WHERE session_id = ? ORDER BY bag_id, topic"));
    st.Bind(1, session_id);
    std::vector<BagTopicRecord> out;
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      out.push_back(BagTopicRecord{st.Int(0), st.Text(1), st.Text(2), st.Int(3), st.OptReal(4),
                                   st.OptReal(5)});
    }
    return out;
  });
}

absl::StatusOr<std::vector<FruitRecord>> SqliteStore::ListFruits(const FruitFilter& f,
                                                                 const PageSpec& page) {
  using Out = absl::StatusOr<std::vector<FruitRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    std::string sql = absl::StrCat(
        "SELECT f.id, f.session_id, f.tree_id, COALESCE(t.name, ''), f.x, f.y, f.z, "
        "f.diameter_m, f.diameter_sigma_m, f.observation_count, m.identity_id",
        kFruitFrom, FruitWhere(f), " AND f.id > ? ORDER BY f.id LIMIT ?");
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare(sql));
    int i = BindFruitFilter(st, f, 1);
    st.Bind(i, page.after_id);
    st.Bind(i + 1, page.limit);
    std::vector<FruitRecord> out;
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      FruitRecord r;
      r.id = st.Int(0);
      r.session_id = st.Int(1);
      if (!st.IsNull(2)) r.tree_id = st.Int(2);
      r.tree = st.Text(3);
      r.x = st.Real(4);
      r.y = st.Real(5);
      r.z = st.Real(6);
      r.diameter_m = st.OptReal(7);
      r.diameter_sigma_m = st.OptReal(8);
      r.observation_count = static_cast<int32_t>(st.Int(9));
      if (!st.IsNull(10)) r.identity_id = st.Int(10);
      out.push_back(std::move(r));
    }
    return out;
  });
}

absl::StatusOr<int64_t> SqliteStore::CountFruitsMatching(const FruitFilter& f) {
  return WithReader<absl::StatusOr<int64_t>>([&](SqliteDb& db) -> absl::StatusOr<int64_t> {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st, db.Prepare(absl::StrCat("SELECT COUNT(*)", kFruitFrom, FruitWhere(f))));
    BindFruitFilter(st, f, 1);
    ORCHARD_RETURN_IF_ERROR(st.Step().status());
    return st.Int(0);
  });
}

absl::StatusOr<std::vector<CountRecord>> SqliteStore::CountFruits(int64_t orchard_id,
                                                                  std::optional<int64_t> session_id,
                                                                  CountGrouping by) {
  using Out = absl::StatusOr<std::vector<CountRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    std::string group = "s.id";
    std::string row_expr = "''", tree_expr = "''";
    if (by == CountGrouping::kRow) {
      row_expr = "COALESCE(r.name, s.row_name)";
      group = absl::StrCat("s.id, ", row_expr);
    } else if (by == CountGrouping::kTree) {
      row_expr = "COALESCE(r.name, s.row_name)";
      tree_expr = "COALESCE(t.name, '')";
      group = absl::StrCat("s.id, ", row_expr, ", ", tree_expr);
    }
    std::string sql = absl::StrCat(
        "SELECT s.id, s.date, ", row_expr, ", ", tree_expr,
        ", COUNT(f.id), COALESCE(AVG(f.diameter_m), 0), COUNT(f.diameter_m) FROM sessions s LEFT "
        "JOIN fruits f ON f.session_id = s.id LEFT JOIN "
        "trees t ON t.id = f.tree_id LEFT JOIN orchard_rows r ON r.id = t.row_id "
        "WHERE s.orchard_id = ?",
        session_id ? " AND s.id = ?" : "", " GROUP BY ", group, " ORDER BY s.date, s.id, 3, 4");
    ORCHARD_ASSIGN_OR_RETURN(Statement st, db.Prepare(sql));
    st.Bind(1, orchard_id);
    if (session_id) st.Bind(2, *session_id);
    std::vector<CountRecord> out;
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, st.Step());
      if (!row) break;
      out.push_back(CountRecord{st.Int(0), st.Text(1), st.Text(2), st.Text(3), st.Int(4),
                                st.Real(5), st.Int(6)});
    }
    return out;
  });
}

absl::StatusOr<std::vector<IdentityRecord>> SqliteStore::ListIdentities(int64_t orchard_id) {
  using Out = absl::StatusOr<std::vector<IdentityRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    std::map<int64_t, IdentityRecord> by_id;
    ORCHARD_ASSIGN_OR_RETURN(
        Statement members,
        db.Prepare("SELECT i.id, m.session_id, m.fruit_id FROM identities i JOIN "
                   "identity_members m ON m.identity_id = i.id WHERE i.orchard_id = ? "
                   "ORDER BY i.id, m.session_id"));
    members.Bind(1, orchard_id);
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, members.Step());
      if (!row) break;
      IdentityRecord& rec = by_id[members.Int(0)];
      rec.id = members.Int(0);
      rec.members.push_back({members.Int(1), members.Int(2)});
    }
    ORCHARD_ASSIGN_OR_RETURN(
        Statement links,
        db.Prepare("SELECT l.identity_id, l.from_fruit, l.to_fruit, l.confidence FROM "
                   "identity_links l JOIN identities i ON i.id = l.identity_id WHERE "
                   "i.orchard_id = ? ORDER BY l.identity_id"));
    links.Bind(1, orchard_id);
    while (true) {
      ORCHARD_ASSIGN_OR_RETURN(bool row, links.Step());
      if (!row) break;
      IdentityRecord& rec = by_id[links.Int(0)];
      rec.id = links.Int(0);
      rec.links.push_back({links.Int(1), links.Int(2), links.Real(3)});
    }
    std::vector<IdentityRecord> out;
    for (auto& [id, rec] : by_id) out.push_back(std::move(rec));
    return out;
  });
}

}  // namespace orchard::store
