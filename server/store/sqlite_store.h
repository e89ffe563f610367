#pragma once

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "server/store/sqlite_db.h"
#include "server/store/store.h"

namespace orchard::store {

int64_t NowMs();

// The embedded SQLite store: one writer connection (serialised), a small pool
// of reader connections that run in parallel with it (WAL).
class SqliteStore final : public Store {
 public:
  // Opens (creating) the database and applies the embedded migrations.
  static absl::StatusOr<std::unique_ptr<SqliteStore>> Open(const std::string& path,
                                                           int readers = 4);

  int schema_version() const { return schema_version_; }

  absl::StatusOr<OrchardRecord> CreateOrchard(const std::string& name) override;
  absl::StatusOr<OrchardRecord> GetOrchard(const std::string& name) override;
  absl::StatusOr<std::vector<OrchardRecord>> ListOrchards(
      const PageSpec& page, const std::vector<std::string>& scope) override;

  absl::Status ReplaceTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees) override;
  absl::Status MergeTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees) override;
  absl::StatusOr<std::vector<TreeRecord>> ListTrees(int64_t orchard_id) override;
  absl::StatusOr<std::vector<TreeRecord>> ListTreesPage(int64_t orchard_id,
                                                        const PageSpec& page) override;

  absl::StatusOr<std::optional<BagRecord>> FindBag(const std::string& sha256) override;
  absl::StatusOr<UploadRecord> CreateUpload(const UploadRecord& u) override;
  absl::StatusOr<std::optional<UploadRecord>> FindOpenUpload(int64_t orchard_id,
                                                             const std::string& sha256,
                                                             int64_t size_bytes) override;
  absl::StatusOr<UploadRecord> GetUpload(int64_t id) override;
  absl::Status SetUploadCommitted(int64_t id, int64_t committed_size) override;
  absl::StatusOr<UploadRecord> CompleteUpload(int64_t id, const BagRecord& bag) override;

  absl::StatusOr<std::pair<SessionRecord, JobRecord>> CreateSessionWithJob(
      int64_t orchard_id, const std::string& date, const std::string& row,
      const std::vector<std::pair<int64_t, std::string>>& bags_with_names,
      const std::string& job_params_json) override;
  absl::StatusOr<SessionRecord> GetSession(int64_t id) override;
  absl::StatusOr<std::vector<SessionRecord>> ListSessions(std::optional<int64_t> orchard_id,
                                                          const std::vector<std::string>& scope,
                                                          const PageSpec& page) override;
  absl::Status DeleteSession(int64_t id) override;
  absl::Status SetSessionState(int64_t id, SessionState state) override;

  absl::StatusOr<JobRecord> GetJob(int64_t id) override;
  absl::StatusOr<std::vector<JobRecord>> ListJobs(const JobFilter& f,
                                                  const PageSpec& page) override;
  absl::StatusOr<JobRecord> RequestCancel(int64_t id) override;
  absl::StatusOr<std::optional<JobRecord>> ClaimNextJob(const std::string& owner,
                                                        int64_t lease_until_ms) override;
  absl::Status RenewLease(int64_t job_id, const std::string& owner,
                          int64_t lease_until_ms) override;
  absl::Status ReleaseJob(int64_t job_id, const std::string& reason) override;
  absl::StatusOr<int> RequeueAbandonedJobs(const std::string& live_owner, int64_t now_ms) override;
  absl::Status SetJobProgress(int64_t job_id, const std::string& stage, double fraction,
                              const std::string& message) override;
  absl::Status FinishJob(int64_t job_id, JobState state, int error_code,
                         const std::string& error_message, const std::string& result_json) override;
  absl::StatusOr<std::vector<std::pair<JobState, int64_t>>> CountJobsByState() override;

  absl::Status StoreLocalizeResult(const LocalizeResult& r) override;
  absl::StatusOr<std::vector<BagTopicRecord>> ListBagTopics(int64_t session_id) override;
  absl::StatusOr<std::vector<FruitRecord>> ListFruits(const FruitFilter& f,
                                                      const PageSpec& page) override;
  absl::StatusOr<int64_t> CountFruitsMatching(const FruitFilter& f) override;
  absl::StatusOr<std::vector<CountRecord>> CountFruits(int64_t orchard_id,
                                                       std::optional<int64_t> session_id,
                                                       CountGrouping by) override;
  absl::StatusOr<std::vector<IdentityRecord>> ListIdentities(int64_t orchard_id) override;

  absl::StatusOr<TokenRecord> CreateToken(const TokenRecord& t) override;
  absl::StatusOr<std::optional<TokenRecord>> FindTokenByHash(const std::string& hash) override;
  absl::StatusOr<std::vector<TokenRecord>> ListTokens() override;
  absl::Status DeleteToken(int64_t id) override;
  absl::StatusOr<int64_t> CountTokens() override;

 private:
  SqliteStore(SqliteDb writer, std::vector<SqliteDb> readers, int schema_version);

  // Runs fn with the writer connection held.
  template <typename T>
  T WithWriter(const std::function<T(SqliteDb&)>& fn) {
    std::lock_guard<std::mutex> lock(writer_mu_);
    return fn(writer_);
  }
  // Runs fn with a pooled reader connection.
  template <typename T>
  T WithReader(const std::function<T(SqliteDb&)>& fn);

  absl::Status ImportTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees, bool replace);
  absl::StatusOr<SessionRecord> ReadSession(SqliteDb& db, int64_t id);
  absl::StatusOr<JobRecord> ReadJob(SqliteDb& db, int64_t id);

  std::mutex writer_mu_;
  SqliteDb writer_;
  std::mutex readers_mu_;
  std::condition_variable readers_cv_;
  std::vector<SqliteDb> readers_;
  int schema_version_;
};

template <typename T>
T SqliteStore::WithReader(const std::function<T(SqliteDb&)>& fn) {
  std::unique_lock<std::mutex> lock(readers_mu_);
  readers_cv_.wait(lock, [&] { return !readers_.empty(); });
  SqliteDb db = std::move(readers_.back());
  readers_.pop_back();
  lock.unlock();
  T out = fn(db);
  lock.lock();
  readers_.push_back(std::move(db));
  readers_cv_.notify_one();
  return out;
}

}  // namespace orchard::store
