// The job queue's workers over a real SQLite store, with runners of the test's own.
#include "server/jobs/job_queue.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include "server/store/blob_store.h"
#include "server/store/sqlite_store.h"
#include "tests/unit/store/temp_dir.h"

namespace orchard::jobs {
namespace {

class JobQueueTest : public ::testing::Test {
 protected:
  void SetUp() override {
    store_ = std::move(*store::SqliteStore::Open(dir_.File("orchard.db")));
    blobs_ = std::make_unique<store::BlobStore>(*store::BlobStore::Open(dir_.path()));
    JobQueueOptions options;
    options.poll_ms = 20;
    queue_ = std::make_unique<JobQueue>(store_.get(), blobs_.get(), options);
    orchard_ = *store_->CreateOrchard("farm");
  }
  void TearDown() override { queue_->Stop(); }

  int64_t QueueSession(const std::string& sha) {
    store::UploadRecord u;
    u.orchard_id = orchard_.id;
    u.file_name = "a.bag";
    u.size_bytes = 10;
    u.sha256 = sha;
    auto up = store_->CreateUpload(u);
    auto done = store_->CompleteUpload(up->id, {0, sha, 10, "bags/" + sha, ""});
    auto s = store_->CreateSessionWithJob(orchard_.id, "2024-06-12", "R1",
                                          {{*done->bag_id, "a.bag"}}, "{}");
    EXPECT_TRUE(s.ok()) << s.status();
    return s->second.id;
  }

  store::JobRecord WaitForEnd(int64_t job) {
    for (int i = 0; i < 500; ++i) {
      auto j = store_->GetJob(job);
      if (j.ok() && store::IsTerminal(j->state)) return *j;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ADD_FAILURE() << "job J" << job << " did not end";
    return *store_->GetJob(job);
  }

  testing::TempDir dir_;
  std::unique_ptr<store::SqliteStore> store_;
  std::unique_ptr<store::BlobStore> blobs_;
  std::unique_ptr<JobQueue> queue_;
  store::OrchardRecord orchard_;
};

TEST_F(JobQueueTest, ARunnerThatThrowsFailsItsJobAndTheWorkerGoesOn) {
  std::atomic<int> runs{0};
  queue_->Register(store::JobKind::kLocalize, [&](JobContext& ctx) -> absl::Status {
    if (++runs == 1) throw std::runtime_error("plugin factory missing");
    return store_->FinishJob(ctx.job().id, store::JobState::kSucceeded, 0, "", "{}");
  });
  const int64_t first = QueueSession(std::string(64, 'a'));
  const int64_t second = QueueSession(std::string(64, 'b'));
  ASSERT_TRUE(queue_->Start().ok());
  const store::JobRecord failed = WaitForEnd(first);
  EXPECT_EQ(failed.state, store::JobState::kFailed);
  EXPECT_EQ(failed.error_code, static_cast<int>(absl::StatusCode::kInternal));
  EXPECT_EQ(failed.error_message, "unexpected error: plugin factory missing");
  EXPECT_EQ(WaitForEnd(second).state, store::JobState::kSucceeded);
  EXPECT_EQ(runs, 2);
}

}  // namespace
}  // namespace orchard::jobs
