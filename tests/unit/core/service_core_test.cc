// The service core over a real SQLite store and blob dir (no transport).
#include "server/api/service_core.h"

#include <gtest/gtest.h>

#include "server/api/auth.h"
#include "server/jobs/job_queue.h"
#include "server/store/blob_store.h"
#include "server/store/sqlite_store.h"
#include "tests/unit/store/temp_dir.h"

namespace orchard::api {
namespace {

constexpr char kAbcSha[] = "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad";

class ServiceCoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::move(*store::SqliteStore::Open(dir_.File("orchard.db")));
    blobs_ = std::make_unique<store::BlobStore>(*store::BlobStore::Open(dir_.path()));
    queue_ = std::make_unique<jobs::JobQueue>(store_.get(), blobs_.get(), jobs::JobQueueOptions());
    ServiceLimits limits;
    limits.min_free_disk_bytes = 0;
    limits.max_upload_bytes = 1000;
    core_ = std::make_unique<ServiceCore>(store_.get(), blobs_.get(), queue_.get(), limits);
  }

  v1::Upload Create(const std::string& sha = kAbcSha, int64_t size = 3) {
    v1::CreateUploadRequest r;
    r.set_orchard("farm");
    r.set_file_name("a.bag");
    r.set_size_bytes(size);
    r.set_sha256(sha);
    auto out = core_->CreateUpload(admin_, r);
    EXPECT_TRUE(out.ok()) << out.status();
    return out->upload();
  }

  absl::StatusOr<v1::WriteResponse> Write(const std::string& name, int64_t off,
                                          const std::string& data, bool finish) {
    v1::WriteRequest w;
    w.set_resource_name(name);
    w.set_write_offset(off);
    w.set_data(data);
    w.set_finish_write(finish);
    return core_->WriteChunk(admin_, w);
  }

  testing::TempDir dir_;
  std::unique_ptr<store::SqliteStore> store_;
  std::unique_ptr<store::BlobStore> blobs_;
  std::unique_ptr<jobs::JobQueue> queue_;
  std::unique_ptr<ServiceCore> core_;
  Principal admin_{"T1", v1::ROLE_ADMIN, ""};
};

TEST_F(ServiceCoreTest, UploadInChunksThenSession) {
  v1::Upload u = Create();
  EXPECT_FALSE(u.complete());
  ASSERT_TRUE(Write(u.name(), 0, "a", false).ok());
  auto wrong = Write(u.name(), 0, "a", false);
  EXPECT_EQ(wrong.status().code(), absl::StatusCode::kOutOfRange);
  v1::QueryWriteStatusRequest q;
  q.set_resource_name(u.name());
  EXPECT_EQ(core_->QueryWriteStatus(admin_, q)->committed_size(), 1);

  v1::CreateSessionRequest early;
  early.set_orchard("farm");
  early.set_date("2024-06-12");
  early.add_uploads(u.name());
  EXPECT_EQ(core_->CreateSession(admin_, early).status().code(),
            absl::StatusCode::kFailedPrecondition);

  auto done = Write(u.name(), 1, "bc", true);
  ASSERT_TRUE(done.ok()) << done.status();
  EXPECT_TRUE(done->upload().complete());
  auto session = core_->CreateSession(admin_, early);
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_EQ(session->session().bags_size(), 1);
  EXPECT_FALSE(session->job().empty());
}

TEST_F(ServiceCoreTest, ChecksumMismatchResetsTheUpload) {
  v1::Upload u = Create(std::string(64, 'e'));
  auto r = Write(u.name(), 0, "abc", true);
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_NE(std::string(r.status().message()).find("SHA-256"), std::string::npos);
  v1::QueryWriteStatusRequest q;
  q.set_resource_name(u.name());
  EXPECT_EQ(core_->QueryWriteStatus(admin_, q)->committed_size(), 0);
  EXPECT_FALSE(core_->QueryWriteStatus(admin_, q)->complete());
}

TEST_F(ServiceCoreTest, SameContentTwiceIsCompleteAtOnce) {
  v1::Upload u = Create();
  ASSERT_TRUE(Write(u.name(), 0, "abc", true).ok());
  v1::Upload again = Create();
  EXPECT_TRUE(again.complete());
  EXPECT_NE(again.name(), u.name());
  EXPECT_EQ(again.bag_id(), Write(u.name(), 0, "", true)->upload().bag_id());
}

TEST_F(ServiceCoreTest, InterruptedUploadIsResumedByCreate) {
  v1::Upload u = Create();
  ASSERT_TRUE(Write(u.name(), 0, "ab", false).ok());
  v1::Upload resumed = Create();
  EXPECT_EQ(resumed.name(), u.name());
  EXPECT_EQ(resumed.committed_size(), 2);
}

TEST_F(ServiceCoreTest, LimitsAndBadInput) {
  v1::CreateUploadRequest r;
  r.set_orchard("farm");
  r.set_file_name("a.bag");
  r.set_sha256(kAbcSha);
  r.set_size_bytes(5000);
  EXPECT_EQ(core_->CreateUpload(admin_, r).status().code(), absl::StatusCode::kInvalidArgument);
  r.set_size_bytes(3);
  r.set_file_name("../../etc/passwd");
  EXPECT_EQ(core_->CreateUpload(admin_, r).status().code(), absl::StatusCode::kInvalidArgument);
  r.set_file_name("a.bag");
  r.set_sha256("xyz");
  EXPECT_EQ(core_->CreateUpload(admin_, r).status().code(), absl::StatusCode::kInvalidArgument);
  v1::Upload u = Create();
  auto past = Write(u.name(), 0, "abcd", false);
  EXPECT_EQ(past.status().code(), absl::StatusCode::kOutOfRange);
}

TEST_F(ServiceCoreTest, RefusesUploadsThatWouldFillTheDisk) {
  ServiceLimits limits;
  limits.min_free_disk_bytes = int64_t{1} << 60;
  ServiceCore tight(store_.get(), blobs_.get(), queue_.get(), limits);
  v1::CreateUploadRequest r;
  r.set_orchard("farm");
  r.set_file_name("a.bag");
  r.set_sha256(kAbcSha);
  r.set_size_bytes(3);
  auto out = tight.CreateUpload(admin_, r);
  EXPECT_EQ(out.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(std::string(out.status().message()).find("disk space"), std::string::npos);
}

TEST_F(ServiceCoreTest, RolesAndScopes) {
  Principal viewer{"T2", v1::ROLE_VIEWER, ""};
  Principal scoped{"T3", v1::ROLE_UPLOADER, "farm"};
  v1::CreateOrchardRequest c;
  c.set_name("farm");
  EXPECT_EQ(core_->CreateOrchard(viewer, c).status().code(), absl::StatusCode::kPermissionDenied);
  ASSERT_TRUE(core_->CreateOrchard(scoped, c).ok());
  c.set_name("other");
  EXPECT_EQ(core_->CreateOrchard(scoped, c).status().code(), absl::StatusCode::kPermissionDenied);
  ASSERT_TRUE(core_->CreateOrchard(admin_, c).ok());
  auto seen = core_->ListOrchards(scoped, v1::ListOrchardsRequest());
  ASSERT_EQ(seen->orchards_size(), 1);
  EXPECT_EQ(seen->orchards(0).name(), "farm");
  EXPECT_EQ(core_->ListOrchards(admin_, v1::ListOrchardsRequest())->orchards_size(), 2);
  v1::CreateTokenRequest t;
  t.set_role(v1::ROLE_VIEWER);
  EXPECT_EQ(core_->CreateToken(scoped, t).status().code(), absl::StatusCode::kPermissionDenied);
}

TEST_F(ServiceCoreTest, TokensAuthenticateByHashedSecret) {
  v1::CreateTokenRequest t;
  t.set_role(v1::ROLE_UPLOADER);
  t.set_orchard("farm");
  auto created = core_->CreateToken(admin_, t);
  ASSERT_TRUE(created.ok());
  auto p = core_->Authenticate(created->secret());
  ASSERT_TRUE(p.ok());
  EXPECT_EQ(p->role, v1::ROLE_UPLOADER);
  EXPECT_EQ(p->orchard_scope, "farm");
  EXPECT_EQ(core_->Authenticate("orch_wrong").status().code(), absl::StatusCode::kUnauthenticated);
  EXPECT_EQ(core_->Authenticate("").status().code(), absl::StatusCode::kUnauthenticated);
  auto rows = store_->ListTokens();
  for (const auto& row : *rows) EXPECT_NE(row.hash, created->secret());
}

TEST_F(ServiceCoreTest, ListSessionsPaginates) {
  v1::Upload u = Create();
  ASSERT_TRUE(Write(u.name(), 0, "abc", true).ok());
  for (int i = 0; i < 5; ++i) {
    v1::CreateSessionRequest s;
    s.set_orchard("farm");
    s.set_date("2024-06-1" + std::to_string(i));
    s.add_uploads(u.name());
    ASSERT_TRUE(core_->CreateSession(admin_, s).ok());
  }
  v1::ListSessionsRequest r;
  r.set_orchard("farm");
  r.set_page_size(2);
  std::vector<std::string> ids;
  while (true) {
    auto page = core_->ListSessions(admin_, r);
    ASSERT_TRUE(page.ok()) << page.status();
    for (const auto& s : page->sessions()) ids.push_back(s.id());
    if (page->next_page_token().empty()) break;
    r.set_page_token(page->next_page_token());
  }
  EXPECT_EQ(ids, (std::vector<std::string>{"S1", "S2", "S3", "S4", "S5"}));
  r.set_orchard("");
  r.set_page_token(core_
                       ->ListSessions(admin_,
                                      [] {
                                        v1::ListSessionsRequest x;
                                        x.set_orchard("farm");
                                        x.set_page_size(2);
                                        return x;
                                      }())
                       ->next_page_token());
  EXPECT_EQ(core_->ListSessions(admin_, r).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace orchard::api
