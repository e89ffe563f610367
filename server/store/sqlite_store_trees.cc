// Tree layouts of the SQLite store.
#include <limits>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "common/base/status_macros.h"
#include "server/store/sqlite_store.h"

namespace orchard::store {
namespace {

absl::Status CheckUniqueNames(const std::vector<TreeRecord>& trees) {
  std::set<std::string> seen;
  for (const TreeRecord& t : trees) {
    if (!seen.insert(t.name).second) {
      return absl::InvalidArgumentError(absl::StrCat("tree id '", t.name, "' appears twice"));
    }
  }
  return absl::OkStatus();
}

// Creates the orchard_rows the trees name.
absl::Status EnsureRows(SqliteDb& db, int64_t orchard_id, const std::vector<TreeRecord>& trees) {
  std::set<std::string> rows;
  for (const TreeRecord& t : trees) {
    if (!t.row.empty()) rows.insert(t.row);
  }
  ORCHARD_ASSIGN_OR_RETURN(Statement ins,
                           db.Prepare("INSERT INTO orchard_rows (orchard_id, name) VALUES (?, ?) "
                                      "ON CONFLICT DO NOTHING"));
  for (const std::string& row : rows) {
    ins.Bind(1, orchard_id).Bind(2, row);
    ORCHARD_RETURN_IF_ERROR(ins.Run());
    ins.Reset();
  }
  return absl::OkStatus();
}

// Deletes the orchard's imported trees whose names are not in `keep`.
absl::Status DeleteImportedExcept(SqliteDb& db, int64_t orchard_id,
                                  const std::vector<TreeRecord>& keep) {
  std::set<std::string> names;
  for (const TreeRecord& t : keep) names.insert(t.name);
  ORCHARD_ASSIGN_OR_RETURN(
      Statement sel,
      db.Prepare("SELECT id, name FROM trees WHERE orchard_id = ? AND source = 'imported'"));
  sel.Bind(1, orchard_id);
  std::vector<int64_t> doomed;
  while (true) {
    ORCHARD_ASSIGN_OR_RETURN(bool row, sel.Step());
    if (!row) break;
    if (names.count(sel.Text(1)) == 0) doomed.push_back(sel.Int(0));
  }
  ORCHARD_ASSIGN_OR_RETURN(Statement del, db.Prepare("DELETE FROM trees WHERE id = ?"));
  for (int64_t id : doomed) {
    del.Bind(1, id);
    ORCHARD_RETURN_IF_ERROR(del.Run());
    del.Reset();
  }
  return absl::OkStatus();
}

absl::Status UpsertTrees(SqliteDb& db, int64_t orchard_id, const std::vector<TreeRecord>& trees) {
  ORCHARD_ASSIGN_OR_RETURN(
      Statement up,
      db.Prepare("INSERT INTO trees (orchard_id, row_id, name, x, y, z, lat, lon, source) "
                 "VALUES (?, (SELECT id FROM orchard_rows WHERE orchard_id = ? AND name = ?), "
                 "?, ?, ?, ?, ?, ?, 'imported') "
                 "ON CONFLICT (orchard_id, name) DO UPDATE SET row_id = excluded.row_id, "
                 "x = excluded.x, y = excluded.y, z = excluded.z, lat = excluded.lat, "
                 "lon = excluded.lon, source = 'imported'"));
  for (const TreeRecord& t : trees) {
    up.Bind(1, orchard_id).Bind(2, orchard_id).Bind(3, t.row).Bind(4, t.name);
    up.Bind(5, t.x).Bind(6, t.y).Bind(7, t.z).Bind(8, t.lat).Bind(9, t.lon);
    ORCHARD_RETURN_IF_ERROR(up.Run());
    up.Reset();
  }
  return absl::OkStatus();
}

TreeRecord ReadTreeRow(const Statement& st) {
  TreeRecord t;
  t.id = st.Int(0);
  t.orchard_id = st.Int(1);
  t.name = st.Text(2);
  t.row = st.Text(3);
  t.x = st.OptReal(4);
  t.y = st.OptReal(5);
  t.z = st.OptReal(6);
  t.lat = st.OptReal(7);
  t.lon = st.OptReal(8);
  t.source = st.Text(9);
  return t;
}

}  // namespace

absl::Status SqliteStore::ImportTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees,
                                      bool replace) {
  ORCHARD_RETURN_IF_ERROR(CheckUniqueNames(trees));
  return WithWriter<absl::Status>([&](SqliteDb& db) -> absl::Status {
    return InTransaction(db, [&]() -> absl::Status {
      ORCHARD_ASSIGN_OR_RETURN(Statement o, db.Prepare("SELECT 1 FROM orchards WHERE id = ?"));
      o.Bind(1, orchard_id);
      ORCHARD_ASSIGN_OR_RETURN(bool exists, o.Step());
      if (!exists) return absl::NotFoundError(absl::StrCat("orchard ", orchard_id, " not found"));
      ORCHARD_RETURN_IF_ERROR(EnsureRows(db, orchard_id, trees));
      if (replace) ORCHARD_RETURN_IF_ERROR(DeleteImportedExcept(db, orchard_id, trees));
      return UpsertTrees(db, orchard_id, trees);
    });
  });
}

absl::Status SqliteStore::ReplaceTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees) {
  return ImportTrees(orchard_id, trees, /*replace=*/true);
}

absl::Status SqliteStore::MergeTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees) {
  return ImportTrees(orchard_id, trees, /*replace=*/false);
}

absl::StatusOr<std::vector<TreeRecord>> SqliteStore::ListTrees(int64_t orchard_id) {
  return ListTreesPage(orchard_id, {0, std::numeric_limits<int>::max()});
}

absl::StatusOr<std::vector<TreeRecord>> SqliteStore::ListTreesPage(int64_t orchard_id,
                                                                   const PageSpec& page) {
  using Out = absl::StatusOr<std::vector<TreeRecord>>;
  return WithReader<Out>([&](SqliteDb& db) -> Out {
    ORCHARD_ASSIGN_OR_RETURN(
        Statement st,
        db.Prepare("SELECT t.id, t.orchard_id, t.name, COALESCE(r.name, ''), t.x, t.y, t.z, "
                   "t.lat, t.lon, t.source FROM trees t "
                   "LEFT JOIN orchard_rows r ON r.id = t.row_id "
                   "WHERE t.orchard_id = ? AND t.id > ? ORDER BY t.id LIMIT ?"));
    st.Bind(1, orchard_id).Bind(2, page.after_id).Bind(3, page.limit);
    return CollectRows(st, ReadTreeRow);
  });
}

}  // namespace orchard::store
