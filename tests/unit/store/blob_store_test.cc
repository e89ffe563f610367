#include "server/store/blob_store.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/unit/store/temp_dir.h"

namespace orchard::store {
namespace {

// SHA-256 of "abc" (FIPS 180-2 test vector).
constexpr char kAbc[] = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";

TEST(BlobStoreTest, ChunksAssembleAndPromoteToContentAddress) {
  testing::TempDir dir;
  auto blobs = BlobStore::Open(dir.path());
  ASSERT_TRUE(blobs.ok());
  ASSERT_TRUE(blobs->WriteAt(7, 0, "a").ok());
  ASSERT_TRUE(blobs->WriteAt(7, 1, "bc").ok());
  EXPECT_EQ(blobs->PartSize(7), 3);
  EXPECT_EQ(*blobs->PartSha256(7), kAbc);
  auto rel = blobs->Promote(7, kAbc);
  ASSERT_TRUE(rel.ok()) << rel.status();
  EXPECT_EQ(*rel, std::string("bags/ba/") + kAbc + ".bag");
  EXPECT_TRUE(std::filesystem::exists(blobs->Absolute(*rel)));
  EXPECT_EQ(blobs->PartSize(7), 0);
}

TEST(BlobStoreTest, SameContentIsStoredOnce) {
  testing::TempDir dir;
  auto blobs = BlobStore::Open(dir.path());
  ASSERT_TRUE(blobs->WriteAt(1, 0, "abc").ok());
  ASSERT_TRUE(blobs->WriteAt(2, 0, "abc").ok());
  auto a = blobs->Promote(1, kAbc);
  auto b = blobs->Promote(2, kAbc);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(*a, *b);
  int files = 0;
  for (auto& e : std::filesystem::recursive_directory_iterator(dir.path() + "/bags")) {
    files += e.is_regular_file();
  }
  EXPECT_EQ(files, 1);
  EXPECT_EQ(blobs->PartSize(2), 0);
}

TEST(BlobStoreTest, RewriteAtOffsetDropsStaleTail) {
  testing::TempDir dir;
  auto blobs = BlobStore::Open(dir.path());
  ASSERT_TRUE(blobs->WriteAt(3, 0, "abcXYZ").ok());
  ASSERT_TRUE(blobs->WriteAt(3, 1, "bc").ok());
  EXPECT_EQ(*blobs->PartSha256(3), kAbc);
}

TEST(BlobStoreTest, DigestIsRightAfterARestartMidUpload) {
  testing::TempDir dir;
  {
    auto blobs = BlobStore::Open(dir.path());
    ASSERT_TRUE(blobs->WriteAt(5, 0, "a").ok());
  }
  auto restarted = BlobStore::Open(dir.path());
  ASSERT_TRUE(restarted->WriteAt(5, 1, "bc").ok());
  EXPECT_EQ(*restarted->PartSha256(5), kAbc);
}

TEST(BlobStoreTest, RunningDigestMatchesFileDigest) {
  testing::TempDir dir;
  auto blobs = BlobStore::Open(dir.path());
  std::string data(3 << 20, 'q');
  for (size_t i = 0; i < data.size(); ++i) data[i] = static_cast<char>(i * 7 + i / 1000);
  for (size_t off = 0; off < data.size(); off += 1 << 20) {
    ASSERT_TRUE(blobs->WriteAt(9, static_cast<int64_t>(off), data.substr(off, 1 << 20)).ok());
  }
  std::string running = *blobs->PartSha256(9);
  EXPECT_EQ(running, *Sha256OfFile(dir.path() + "/uploads/9.part"));
}

TEST(BlobStoreTest, PromoteRejectsNonHexDigest) {
  testing::TempDir dir;
  auto blobs = BlobStore::Open(dir.path());
  ASSERT_TRUE(blobs->WriteAt(3, 0, "abc").ok());
  auto r = blobs->Promote(3, "../../etc/passwd");
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
}

TEST(BlobStoreTest, HexDigestCheck) {
  EXPECT_TRUE(IsHexSha256(kAbc));
  EXPECT_FALSE(IsHexSha256("abc"));
  EXPECT_FALSE(IsHexSha256(std::string(64, 'G')));
  EXPECT_FALSE(IsHexSha256(std::string(63, 'a') + "/"));
}

}  // namespace
}  // namespace orchard::store
