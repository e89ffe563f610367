#include "server/store/migrate.h"

#include <gtest/gtest.h>

#include "tests/unit/store/temp_dir.h"

namespace orchard::store {
namespace {

std::vector<std::string> Tables(SqliteDb& db) {
  auto st = db.Prepare("SELECT name FROM sqlite_master WHERE type = 'table' ORDER BY name");
  std::vector<std::string> out;
  while (*st->Step()) out.push_back(st->Text(0));
  return out;
}

TEST(MigrateTest, AppliesEmbeddedMigrationsAndSetsUserVersion) {
  testing::TempDir dir;
  auto db = SqliteDb::Open(dir.File("a.db"));
  ASSERT_TRUE(db.ok());
  auto v = ApplyMigrations(*db, EmbeddedMigrations());
  ASSERT_TRUE(v.ok()) << v.status();
  EXPECT_EQ(*v, EmbeddedMigrations().back().version);
  EXPECT_EQ(*SchemaVersion(*db), *v);
  std::vector<std::string> tables = Tables(*db);
  for (const char* t :
       {"orchards", "trees", "sessions", "bags", "uploads", "jobs", "fruits", "observations",
        "fruit_sizes", "identities", "identity_members", "identity_links", "tokens"}) {
    EXPECT_NE(std::find(tables.begin(), tables.end(), t), tables.end()) << t;
  }
}

TEST(MigrateTest, IsIdempotent) {
  testing::TempDir dir;
  auto db = SqliteDb::Open(dir.File("a.db"));
  ASSERT_TRUE(ApplyMigrations(*db, EmbeddedMigrations()).ok());
  auto again = ApplyMigrations(*db, EmbeddedMigrations());
  ASSERT_TRUE(again.ok()) << again.status();
}

TEST(MigrateTest, FailedMigrationRollsBackWithItsVersion) {
  testing::TempDir dir;
  auto db = SqliteDb::Open(dir.File("a.db"));
  std::vector<Migration> ms = {{1, "0001_ok", "CREATE TABLE a (x INTEGER);"},
                               {2, "0002_bad", "CREATE TABLE b (y INTEGER); NOT SQL;"}};
  auto v = ApplyMigrations(*db, ms);
  ASSERT_FALSE(v.ok());
  EXPECT_NE(std::string(v.status().message()).find("0002_bad"), std::string::npos);
  EXPECT_EQ(*SchemaVersion(*db), 1);
  std::vector<std::string> tables = Tables(*db);
  EXPECT_EQ(tables, std::vector<std::string>{"a"});
}

TEST(MigrateTest, RefusesDatabaseNewerThanBinary) {
  testing::TempDir dir;
  auto db = SqliteDb::Open(dir.File("a.db"));
  ASSERT_TRUE(db->Exec("PRAGMA user_version = 99").ok());
  auto v = ApplyMigrations(*db, EmbeddedMigrations());
  ASSERT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), absl::StatusCode::kFailedPrecondition);
}

TEST(MigrateTest, ForeignKeysAndWalAreOn) {
  testing::TempDir dir;
  auto db = SqliteDb::Open(dir.File("a.db"));
  auto fk = db->Prepare("PRAGMA foreign_keys");
  ASSERT_TRUE(*fk->Step());
  EXPECT_EQ(fk->Int(0), 1);
  auto wal = db->Prepare("PRAGMA journal_mode");
  ASSERT_TRUE(*wal->Step());
  EXPECT_EQ(wal->Text(0), "wal");
}

}  // namespace
}  // namespace orchard::store
