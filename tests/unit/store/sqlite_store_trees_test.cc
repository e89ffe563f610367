// Tree layouts of the SQLite store: ReplaceTrees, MergeTrees, ListTrees, and
// what a re-import does to fruits assigned to trees.
#include <gtest/gtest.h>

#include <map>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/store/sqlite_store.h"
#include "tests/unit/store/temp_dir.h"

namespace orchard::store {
namespace {

TreeRecord Xy(const std::string& name, const std::string& row, double x, double y) {
  TreeRecord t;
  t.name = name;
  t.row = row;
  t.x = x;
  t.y = y;
  return t;
}

class SqliteStoreTreesTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = SqliteStore::Open(dir_.File("orchard.db"));
    ASSERT_TRUE(s.ok()) << s.status();
    store_ = std::move(*s);
    auto o = store_->CreateOrchard("farm");
    ASSERT_TRUE(o.ok());
    orchard_ = *o;
  }

  std::map<std::string, TreeRecord> TreesByName() {
    auto trees = store_->ListTrees(orchard_.id);
    EXPECT_TRUE(trees.ok()) << trees.status();
    std::map<std::string, TreeRecord> out;
    for (const TreeRecord& t : *trees) out[t.name] = t;
    return out;
  }

  // A second connection for what the store has no call for (fruits by hand).
  SqliteDb Raw() {
    auto db = SqliteDb::Open(dir_.File("orchard.db"));
    EXPECT_TRUE(db.ok()) << db.status();
    return std::move(*db);
  }

  int64_t Scalar(const std::string& sql) {
    SqliteDb db = Raw();
    auto st = db.Prepare(sql);
    EXPECT_TRUE(st.ok()) << st.status();
    auto row = st->Step();
    EXPECT_TRUE(row.ok() && *row) << sql;
    return st->IsNull(0) ? -1 : st->Int(0);
  }

  testing::TempDir dir_;
  std::unique_ptr<SqliteStore> store_;
  OrchardRecord orchard_;
};

TEST_F(SqliteStoreTreesTest, ReplaceStoresRowsPositionsAndLatLon) {
  TreeRecord geo;
  geo.name = "G1";
  geo.row = "R2";
  geo.lat = 46.5;
  geo.lon = -11.25;
  TreeRecord with_z = Xy("T2", "R1", 3.5, -1.0);
  with_z.z = 0.25;
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "R1", 1, 2), with_z, geo}).ok());

  auto trees = store_->ListTrees(orchard_.id);
  ASSERT_TRUE(trees.ok()) << trees.status();
  ASSERT_EQ(trees->size(), 3u);
  EXPECT_EQ((*trees)[0].name, "T1");  // in import order
  EXPECT_EQ((*trees)[0].row, "R1");
  EXPECT_EQ((*trees)[0].x, 1.0);
  EXPECT_EQ((*trees)[0].y, 2.0);
  EXPECT_FALSE((*trees)[0].z.has_value());
  EXPECT_FALSE((*trees)[0].lat.has_value());
  EXPECT_EQ((*trees)[0].source, "imported");
  EXPECT_EQ((*trees)[0].orchard_id, orchard_.id);
  EXPECT_EQ((*trees)[1].z, 0.25);
  EXPECT_EQ((*trees)[2].name, "G1");
  EXPECT_EQ((*trees)[2].row, "R2");
  EXPECT_FALSE((*trees)[2].x.has_value());
  EXPECT_EQ((*trees)[2].lat, 46.5);
  EXPECT_EQ((*trees)[2].lon, -11.25);

  EXPECT_EQ(store_->GetOrchard("farm")->tree_count, 3);
  EXPECT_EQ(Scalar(absl::StrCat("SELECT COUNT(*) FROM orchard_rows WHERE orchard_id = ",
                                orchard_.id, " AND name IN ('R1', 'R2')")),
            2);
}

TEST_F(SqliteStoreTreesTest, TreeWithoutRowHasNoRowId) {
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "", 0, 0)}).ok());
  EXPECT_EQ(TreesByName()["T1"].row, "");
  EXPECT_EQ(Scalar("SELECT row_id FROM trees WHERE name = 'T1'"), -1);
}

TEST_F(SqliteStoreTreesTest, ReplaceRemovesUnlistedAndKeepsIdsOfListed) {
  ASSERT_TRUE(store_
                  ->ReplaceTrees(orchard_.id,
                                 {Xy("T1", "R1", 1, 1), Xy("T2", "R1", 2, 2), Xy("T3", "R1", 3, 3)})
                  .ok());
  const int64_t t2_id = TreesByName()["T2"].id;
  ASSERT_TRUE(
      store_->ReplaceTrees(orchard_.id, {Xy("T2", "R9", 20, 21), Xy("T4", "R1", 4, 4)}).ok());
  auto trees = TreesByName();
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees.count("T1"), 0u);
  EXPECT_EQ(trees["T2"].id, t2_id);  // same tree, updated in place
  EXPECT_EQ(trees["T2"].row, "R9");
  EXPECT_EQ(trees["T2"].x, 20.0);
  EXPECT_EQ(trees.count("T4"), 1u);
  EXPECT_EQ(store_->GetOrchard("farm")->tree_count, 2);
}

TEST_F(SqliteStoreTreesTest, MergeAddsAndUpdatesWithoutRemoving) {
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "R1", 1, 1), Xy("T2", "R1", 2, 2)}).ok());
  ASSERT_TRUE(store_->MergeTrees(orchard_.id, {Xy("T2", "R1", 5, 5), Xy("T3", "R2", 3, 3)}).ok());
  auto trees = TreesByName();
  ASSERT_EQ(trees.size(), 3u);
  EXPECT_EQ(trees["T1"].x, 1.0);
  EXPECT_EQ(trees["T2"].x, 5.0);
  EXPECT_EQ(trees["T3"].row, "R2");
}

TEST_F(SqliteStoreTreesTest, DuplicateNamesAreRejectedAndNothingChanges) {
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "R1", 1, 1)}).ok());
  absl::Status s = store_->ReplaceTrees(orchard_.id, {Xy("T5", "R1", 1, 1), Xy("T5", "R1", 2, 2)});
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(s.message().find("T5"), absl::string_view::npos) << s;
  auto trees = TreesByName();
  ASSERT_EQ(trees.size(), 1u);
  EXPECT_EQ(trees.count("T1"), 1u);
}

TEST_F(SqliteStoreTreesTest, UnknownOrchardIsNotFound) {
  EXPECT_EQ(store_->ReplaceTrees(orchard_.id + 100, {Xy("T1", "R1", 1, 1)}).code(),
            absl::StatusCode::kNotFound);
  EXPECT_TRUE(store_->ListTrees(orchard_.id + 100)->empty());
}

TEST_F(SqliteStoreTreesTest, ListTreesPageContinuesAfterTheLastId) {
  std::vector<TreeRecord> trees;
  for (int i = 0; i < 5; ++i) trees.push_back(Xy(absl::StrCat("T", i), "R1", i, 0));
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, trees).ok());
  auto other = store_->CreateOrchard("other");
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(store_->ReplaceTrees(other->id, {Xy("X", "R1", 0, 0)}).ok());

  auto first = store_->ListTreesPage(orchard_.id, {0, 2});
  ASSERT_TRUE(first.ok()) << first.status();
  ASSERT_EQ(first->size(), 2u);
  EXPECT_EQ((*first)[0].name, "T0");
  EXPECT_EQ((*first)[1].name, "T1");
  auto rest = store_->ListTreesPage(orchard_.id, {(*first)[1].id, 10});
  ASSERT_TRUE(rest.ok()) << rest.status();
  ASSERT_EQ(rest->size(), 3u);
  EXPECT_EQ((*rest)[0].name, "T2");
  EXPECT_EQ((*rest)[2].name, "T4");
  EXPECT_TRUE(store_->ListTreesPage(orchard_.id, {(*rest)[2].id, 10})->empty());
  EXPECT_EQ(store_->ListTrees(orchard_.id)->size(), 5u);
}

TEST_F(SqliteStoreTreesTest, TreesOfOtherOrchardsAreUntouched) {
  auto other = store_->CreateOrchard("other");
  ASSERT_TRUE(other.ok());
  ASSERT_TRUE(store_->ReplaceTrees(other->id, {Xy("T1", "R1", 7, 7)}).ok());
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "R1", 1, 1)}).ok());
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T2", "R1", 2, 2)}).ok());
  auto theirs = store_->ListTrees(other->id);
  ASSERT_EQ(theirs->size(), 1u);
  EXPECT_EQ((*theirs)[0].x, 7.0);
}

TEST_F(SqliteStoreTreesTest, ReimportKeepsFruitsAndAssignmentsOfKeptTrees) {
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "R1", 1, 1), Xy("T2", "R1", 2, 2)}).ok());
  auto before = TreesByName();
  {
    SqliteDb db = Raw();
    ASSERT_TRUE(db.Exec(absl::StrCat("INSERT INTO sessions (id, orchard_id, date, state, "
                                     "create_time) VALUES (1, ",
                                     orchard_.id, ", '2024-06-12', 'done', 0)"))
                    .ok());
    ASSERT_TRUE(
        db.Exec(absl::StrCat("INSERT INTO fruits (id, session_id, tree_id, x, y, z) "
                             "VALUES (1, 1, ",
                             before["T1"].id, ", 0, 0, 0), (2, 1, ", before["T2"].id, ", 0, 0, 0)"))
            .ok());
  }
  ASSERT_TRUE(
      store_->ReplaceTrees(orchard_.id, {Xy("T2", "R1", 2.5, 2), Xy("T3", "R1", 3, 3)}).ok());
  EXPECT_EQ(Scalar("SELECT COUNT(*) FROM fruits"), 2);               // no fruit deleted
  EXPECT_EQ(Scalar("SELECT tree_id FROM fruits WHERE id = 1"), -1);  // T1 gone: unassigned
  EXPECT_EQ(Scalar("SELECT tree_id FROM fruits WHERE id = 2"), before["T2"].id);
}

TEST_F(SqliteStoreTreesTest, ImportTurnsDetectedTreeOfSameNameIntoImported) {
  {
    SqliteDb db = Raw();
    ASSERT_TRUE(db.Exec(absl::StrCat("INSERT INTO trees (orchard_id, name, x, y, z, source) "
                                     "VALUES (",
                                     orchard_.id, ", 'T1', 9, 9, 0, 'detected'), (", orchard_.id,
                                     ", 'D7', 5, 5, 0, 'detected')"))
                    .ok());
  }
  ASSERT_TRUE(store_->ReplaceTrees(orchard_.id, {Xy("T1", "R1", 1, 1)}).ok());
  auto trees = TreesByName();
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees["T1"].source, "imported");
  EXPECT_EQ(trees["T1"].x, 1.0);
  EXPECT_FALSE(trees["T1"].z.has_value());
  EXPECT_EQ(trees["D7"].source, "detected");  // replace only touches the imported layout
}

}  // namespace
}  // namespace orchard::store
