#include "server/store/sqlite_store.h"

#include <gtest/gtest.h>

#include <thread>

#include "tests/unit/store/temp_dir.h"

namespace orchard::store {
namespace {

class SqliteStoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = SqliteStore::Open(dir_.File("orchard.db"));
    ASSERT_TRUE(s.ok()) << s.status();
    store_ = std::move(*s);
    auto o = store_->CreateOrchard("farm");
    ASSERT_TRUE(o.ok());
    orchard_ = *o;
  }

  // A finished upload's bag.
  int64_t AddBag(const std::string& sha) {
    UploadRecord u;
    u.orchard_id = orchard_.id;
    u.file_name = "a.bag";
    u.size_bytes = 10;
    u.sha256 = sha;
    auto up = store_->CreateUpload(u);
    EXPECT_TRUE(up.ok());
    auto done = store_->CompleteUpload(up->id, {0, sha, 10, "bags/" + sha, ""});
    EXPECT_TRUE(done.ok()) << done.status();
    return *done->bag_id;
  }

  std::pair<SessionRecord, JobRecord> AddSession(const std::string& date = "2024-06-12") {
    int64_t bag = AddBag(std::string(63, 'a') + std::to_string(next_bag_++ % 10));
    auto s = store_->CreateSessionWithJob(orchard_.id, date, "R1", {{bag, "a.bag"}}, "{}");
    EXPECT_TRUE(s.ok()) << s.status();
    return *s;
  }

  testing::TempDir dir_;
  std::unique_ptr<SqliteStore> store_;
  OrchardRecord orchard_;
  int next_bag_ = 0;
};

TEST_F(SqliteStoreTest, OrchardNamesAreUnique) {
  auto again = store_->CreateOrchard("farm");
  EXPECT_EQ(again.status().code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(store_->GetOrchard("nope").status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SqliteStoreTest, ListOrchardsPagesAndFiltersByScope) {
  ASSERT_TRUE(store_->CreateOrchard("b").ok());
  ASSERT_TRUE(store_->CreateOrchard("c").ok());
  auto first = store_->ListOrchards({0, 2}, {});
  ASSERT_EQ(first->size(), 2u);
  auto rest = store_->ListOrchards({first->back().id, 2}, {});
  ASSERT_EQ(rest->size(), 1u);
  EXPECT_EQ((*rest)[0].name, "c");
  auto scoped = store_->ListOrchards({0, 10}, {"b"});
  ASSERT_EQ(scoped->size(), 1u);
  EXPECT_EQ((*scoped)[0].name, "b");
}

TEST_F(SqliteStoreTest, SameContentIsOneBagRow) {
  std::string sha(64, 'c');
  int64_t a = AddBag(sha);
  int64_t b = AddBag(sha);
  EXPECT_EQ(a, b);
  EXPECT_TRUE(store_->FindBag(sha)->has_value());
}

TEST_F(SqliteStoreTest, OpenUploadIsFoundForResume) {
  UploadRecord u{0, orchard_.id, "", "x.bag", 100, std::string(64, 'd'), 0, false, {}};
  auto up = store_->CreateUpload(u);
  ASSERT_TRUE(store_->SetUploadCommitted(up->id, 40).ok());
  auto found = store_->FindOpenUpload(orchard_.id, u.sha256, 100);
  ASSERT_TRUE(found.ok() && found->has_value());
  EXPECT_EQ((*found)->id, up->id);
  EXPECT_EQ((*found)->committed_size, 40);
  EXPECT_FALSE(store_->FindOpenUpload(orchard_.id, u.sha256, 101)->has_value());
}

TEST_F(SqliteStoreTest, SessionAndItsJobAreCreatedTogether) {
  auto [session, job] = AddSession();
  EXPECT_EQ(session.state, SessionState::kQueued);
  EXPECT_EQ(session.bags.size(), 1u);
  EXPECT_EQ(job.state, JobState::kQueued);
  EXPECT_EQ(job.session_id, session.id);
  EXPECT_EQ(store_->GetSession(session.id)->latest_job_id, job.id);
}

TEST_F(SqliteStoreTest, ClaimsOldestQueuedJobOnce) {
  auto a = AddSession().second;
  auto b = AddSession().second;
  auto first = store_->ClaimNextJob("me", NowMs() + 10000);
  auto waits = store_->ClaimNextJob("me", NowMs() + 10000);  // `a` of the orchard runs
  ASSERT_TRUE(first->has_value());
  EXPECT_EQ((*first)->id, a.id);
  EXPECT_FALSE(waits->has_value());
  EXPECT_EQ((*first)->attempts, 1);
  EXPECT_EQ(store_->GetSession(*a.session_id)->state, SessionState::kProcessing);
  ASSERT_TRUE(store_->FinishJob(a.id, JobState::kSucceeded, 0, "", "{}").ok());
  auto second = store_->ClaimNextJob("me", NowMs() + 10000);
  auto none = store_->ClaimNextJob("me", NowMs() + 10000);
  ASSERT_TRUE(second->has_value());
  EXPECT_EQ((*second)->id, b.id);
  EXPECT_FALSE(none->has_value());
}

TEST_F(SqliteStoreTest, OrchardsRunSideBySideTheirJobsOneAtATime) {
  auto a1 = AddSession().second;
  auto a2 = AddSession().second;
  auto other = store_->CreateOrchard("other");
  ASSERT_TRUE(other.ok());
  const OrchardRecord farm = orchard_;
  orchard_ = *other;
  auto b1 = AddSession().second;
  orchard_ = farm;
  auto first = store_->ClaimNextJob("w0", NowMs() + 10000);
  auto beside = store_->ClaimNextJob("w1", NowMs() + 10000);  // a2 waits for a1
  ASSERT_TRUE(first->has_value() && beside->has_value());
  EXPECT_EQ((*first)->id, a1.id);
  EXPECT_EQ((*beside)->id, b1.id);
  EXPECT_FALSE(store_->ClaimNextJob("w0", NowMs() + 10000)->has_value());
  EXPECT_EQ(store_->GetJob(a2.id)->state, JobState::kQueued);
  EXPECT_EQ(store_->GetJob(a2.id)->message,
            "waiting for J" + std::to_string(a1.id) + ", an earlier job of orchard farm");
  EXPECT_EQ(a1.message, kJobWaitingForAWorker);
  ASSERT_TRUE(store_->FinishJob(a1.id, JobState::kFailed, 9, "bad bag", "{}").ok());
  auto next = store_->ClaimNextJob("w0", NowMs() + 10000);
  ASSERT_TRUE(next->has_value());
  EXPECT_EQ((*next)->id, a2.id);
}

TEST_F(SqliteStoreTest, ConcurrentClaimsNeverShareAJob) {
  for (int i = 0; i < 20; ++i) {
    auto o = store_->CreateOrchard("o" + std::to_string(i));
    ASSERT_TRUE(o.ok());
    orchard_ = *o;
    AddSession();
  }
  std::vector<int64_t> claimed[2];
  std::thread t[2];
  for (int k = 0; k < 2; ++k) {
    t[k] = std::thread([&, k] {
      while (true) {
        auto j = store_->ClaimNextJob("w" + std::to_string(k), NowMs() + 10000);
        if (!j.ok() || !j->has_value()) break;
        claimed[k].push_back((*j)->id);
      }
    });
  }
  t[0].join();
  t[1].join();
  std::vector<int64_t> all = claimed[0];
  all.insert(all.end(), claimed[1].begin(), claimed[1].end());
  std::sort(all.begin(), all.end());
  EXPECT_EQ(all.size(), 20u);
  EXPECT_EQ(std::unique(all.begin(), all.end()), all.end());
}

TEST_F(SqliteStoreTest, AbandonedRunningJobsAreRequeued) {
  auto job = AddSession().second;
  ASSERT_TRUE(store_->ClaimNextJob("dead-process", NowMs() + 100000)->has_value());
  EXPECT_EQ(*store_->RequeueAbandonedJobs("dead-process", NowMs()), 0);
  EXPECT_EQ(*store_->RequeueAbandonedJobs("new-process", NowMs()), 1);
  auto j = store_->GetJob(job.id);
  EXPECT_EQ(j->state, JobState::kQueued);
  EXPECT_EQ(store_->GetSession(*job.session_id)->state, SessionState::kQueued);
  auto again = store_->ClaimNextJob("new-process", NowMs() + 1000);
  EXPECT_EQ((*again)->attempts, 2);
}

TEST_F(SqliteStoreTest, CancelQueuedIsImmediateRunningIsFlagged) {
  auto queued = AddSession().second;
  auto running = AddSession().second;
  ASSERT_TRUE(store_->ClaimNextJob("me", NowMs() + 10000).ok());  // claims `queued`
  auto c1 = store_->RequestCancel(queued.id);
  EXPECT_EQ(c1->state, JobState::kRunning);
  EXPECT_TRUE(c1->cancel_requested);
  auto c2 = store_->RequestCancel(running.id);
  EXPECT_EQ(c2->state, JobState::kCancelled);
}

TEST_F(SqliteStoreTest, LocalizeResultReplacesEarlierResult) {
  auto [session, job] = AddSession();
  ASSERT_TRUE(store_->ClaimNextJob("me", NowMs() + 10000).ok());
  LocalizeResult r;
  r.job_id = job.id;
  r.session_id = session.id;
  r.topics = {{session.bags[0].id, "/a", "t", 3, 1.0, 2.0},
              {session.bags[0].id, "/b", "t", 4, {}, {}}};
  FruitRecord f;
  f.x = 1;
  f.diameter_m = 0.07;
  f.observations = {{1, 0.1, 0, 0, 10, 10, 5, 5}, {2, 0.2, 1, 1, 11, 11, 6, 6}};
  r.fruits = {f, f, f};
  ASSERT_TRUE(store_->StoreLocalizeResult(r).ok());
  ASSERT_TRUE(store_->StoreLocalizeResult(r).ok());  // a re-run after a crash
  EXPECT_EQ(store_->ListBagTopics(session.id)->size(), 2u);
  EXPECT_EQ(*store_->CountFruitsMatching({orchard_.id, session.id, {}}), 3);
  auto s = store_->GetSession(session.id);
  EXPECT_EQ(s->state, SessionState::kDone);
  EXPECT_EQ(s->fruit_count, 3);
  EXPECT_EQ(store_->GetJob(job.id)->state, JobState::kSucceeded);
}

TEST_F(SqliteStoreTest, FailedJobMarksSessionFailed) {
  auto [session, job] = AddSession();
  ASSERT_TRUE(store_->ClaimNextJob("me", NowMs() + 10000).ok());
  ASSERT_TRUE(store_->FinishJob(job.id, JobState::kFailed, 9, "bad bag", "{}").ok());
  auto j = store_->GetJob(job.id);
  EXPECT_EQ(j->state, JobState::kFailed);
  EXPECT_EQ(j->error_message, "bad bag");
  EXPECT_EQ(store_->GetSession(session.id)->state, SessionState::kFailed);
}

TEST_F(SqliteStoreTest, SessionWithActiveJobCannotBeDeleted) {
  auto [session, job] = AddSession();
  EXPECT_EQ(store_->DeleteSession(session.id).code(), absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(store_->RequestCancel(job.id).ok());
  EXPECT_TRUE(store_->DeleteSession(session.id).ok());
  EXPECT_EQ(store_->GetSession(session.id).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SqliteStoreTest, CountsGroupBySession) {
  auto a = AddSession("2024-06-12");
  auto b = AddSession("2024-07-04");
  ASSERT_TRUE(store_->ClaimNextJob("me", NowMs() + 10000).ok());
  LocalizeResult r;
  r.job_id = a.second.id;
  r.session_id = a.first.id;
  r.fruits.resize(5);
  ASSERT_TRUE(store_->StoreLocalizeResult(r).ok());
  auto counts = store_->CountFruits(orchard_.id, std::nullopt, CountGrouping::kSession);
  ASSERT_EQ(counts->size(), 2u);
  EXPECT_EQ((*counts)[0].date, "2024-06-12");
  EXPECT_EQ((*counts)[0].count, 5);
  EXPECT_EQ((*counts)[1].count, 0);
}

TEST_F(SqliteStoreTest, TokensAreFoundByHashOnly) {
  TokenRecord t;
  t.name = "ci";
  t.hash = "h1";
  t.role = Role::kUploader;
  t.orchard = "farm";
  auto created = store_->CreateToken(t);
  ASSERT_TRUE(created.ok());
  auto found = store_->FindTokenByHash("h1");
  ASSERT_TRUE(found->has_value());
  EXPECT_EQ((*found)->role, Role::kUploader);
  EXPECT_EQ((*found)->orchard, "farm");
  EXPECT_FALSE(store_->FindTokenByHash("h2")->has_value());
  ASSERT_TRUE(store_->DeleteToken(created->id).ok());
  EXPECT_FALSE(store_->FindTokenByHash("h1")->has_value());
}

}  // namespace
}  // namespace orchard::store
