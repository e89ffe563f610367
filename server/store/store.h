#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "server/store/records.h"

namespace orchard::store {

// A page of rows after `after_id` (exclusive), `limit` rows at most.
struct PageSpec {
  int64_t after_id = 0;
  int limit = 100;
};

// The server's storage behind one interface (SQLite is the embedded default;
// a server database can implement it later without touching handlers or core).
// NotFound for missing rows, FailedPrecondition for state conflicts.
class Store {
 public:
  virtual ~Store() = default;

  // Orchards.
  virtual absl::StatusOr<OrchardRecord> CreateOrchard(const std::string& name) = 0;
  virtual absl::StatusOr<OrchardRecord> GetOrchard(const std::string& name) = 0;
  virtual absl::StatusOr<std::vector<OrchardRecord>> ListOrchards(
      const PageSpec& page, const std::vector<std::string>& scope) = 0;

  // Trees. ReplaceTrees makes `trees` the orchard's imported layout (imported
  // trees not listed are deleted); MergeTrees adds them and updates the trees
  // of the same names. Both run in one transaction, create the rows named in
  // orchard_rows and mark the trees "imported" (a detected tree of the same
  // name becomes imported). A tree that keeps its name keeps its id, so fruits
  // assigned to it stay assigned (not recomputed); fruits of a deleted tree
  // become unassigned (fruits.tree_id ON DELETE SET NULL); no fruit is deleted.
  // InvalidArgument for a duplicate name.
  virtual absl::Status ReplaceTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees) = 0;
  virtual absl::Status MergeTrees(int64_t orchard_id, const std::vector<TreeRecord>& trees) = 0;
  // All trees of the orchard (imported and detected) in the order they were
  // first stored.
  virtual absl::StatusOr<std::vector<TreeRecord>> ListTrees(int64_t orchard_id) = 0;
  // The same, `page.limit` trees after the tree of id `page.after_id`.
  virtual absl::StatusOr<std::vector<TreeRecord>> ListTreesPage(int64_t orchard_id,
                                                                const PageSpec& page) = 0;

  // Bags and uploads.
  virtual absl::StatusOr<std::optional<BagRecord>> FindBag(const std::string& sha256) = 0;
  virtual absl::StatusOr<UploadRecord> CreateUpload(const UploadRecord& u) = 0;
  virtual absl::StatusOr<std::optional<UploadRecord>> FindOpenUpload(int64_t orchard_id,
                                                                     const std::string& sha256,
                                                                     int64_t size_bytes) = 0;
  virtual absl::StatusOr<UploadRecord> GetUpload(int64_t id) = 0;
  virtual absl::Status SetUploadCommitted(int64_t id, int64_t committed_size) = 0;
  // Records the bag (once per content) and marks the upload complete.
  virtual absl::StatusOr<UploadRecord> CompleteUpload(int64_t id, const BagRecord& bag) = 0;

  // Sessions. Creating one queues its localization job in the same transaction.
  virtual absl::StatusOr<std::pair<SessionRecord, JobRecord>> CreateSessionWithJob(
      int64_t orchard_id, const std::string& date, const std::string& row,
      const std::vector<std::pair<int64_t, std::string>>& bags_with_names,
      const std::string& job_params_json) = 0;
  virtual absl::StatusOr<SessionRecord> GetSession(int64_t id) = 0;
  virtual absl::StatusOr<std::vector<SessionRecord>> ListSessions(
      std::optional<int64_t> orchard_id, const std::vector<std::string>& scope,
      const PageSpec& page) = 0;
  virtual absl::Status DeleteSession(int64_t id) = 0;
  virtual absl::Status SetSessionState(int64_t id, SessionState state) = 0;

  // Jobs.
  virtual absl::StatusOr<JobRecord> GetJob(int64_t id) = 0;
  virtual absl::StatusOr<std::vector<JobRecord>> ListJobs(const JobFilter& f,
                                                          const PageSpec& page) = 0;
  // Queued: cancelled at once; running: flagged for the worker.
  virtual absl::StatusOr<JobRecord> RequestCancel(int64_t id) = 0;
  // The oldest queued job of an orchard with no running job, now running under `owner` until
  // lease_until_ms. Jobs of one orchard run one at a time in the order they were queued, so
  // each session's job sees the results of the earlier ones (the camera turn it may reuse,
  // the sessions an association joins), whatever the number of workers.
  virtual absl::StatusOr<std::optional<JobRecord>> ClaimNextJob(const std::string& owner,
                                                                int64_t lease_until_ms) = 0;
  virtual absl::Status RenewLease(int64_t job_id, const std::string& owner,
                                  int64_t lease_until_ms) = 0;
  // Puts a running job back in the queue (shutdown checkpoint); it re-runs from scratch.
  virtual absl::Status ReleaseJob(int64_t job_id, const std::string& reason) = 0;
  // Running jobs of other (dead) owners, or whose lease expired, go back to queued.
  virtual absl::StatusOr<int> RequeueAbandonedJobs(const std::string& live_owner,
                                                   int64_t now_ms) = 0;
  virtual absl::Status SetJobProgress(int64_t job_id, const std::string& stage, double fraction,
                                      const std::string& message) = 0;
  virtual absl::Status FinishJob(int64_t job_id, JobState state, int error_code,
                                 const std::string& error_message,
                                 const std::string& result_json) = 0;
  virtual absl::StatusOr<std::vector<std::pair<JobState, int64_t>>> CountJobsByState() = 0;

  // Results.
  virtual absl::Status StoreLocalizeResult(const LocalizeResult& r) = 0;
  virtual absl::StatusOr<std::vector<BagTopicRecord>> ListBagTopics(int64_t session_id) = 0;
  virtual absl::StatusOr<std::vector<FruitRecord>> ListFruits(const FruitFilter& f,
                                                              const PageSpec& page) = 0;
  virtual absl::StatusOr<int64_t> CountFruitsMatching(const FruitFilter& f) = 0;
  virtual absl::StatusOr<std::vector<CountRecord>> CountFruits(int64_t orchard_id,
                                                               std::optional<int64_t> session_id,
                                                               CountGrouping by) = 0;
  virtual absl::StatusOr<std::vector<IdentityRecord>> ListIdentities(int64_t orchard_id) = 0;

  // Tokens (hashes only).
  virtual absl::StatusOr<TokenRecord> CreateToken(const TokenRecord& t) = 0;
  virtual absl::StatusOr<std::optional<TokenRecord>> FindTokenByHash(const std::string& hash) = 0;
  virtual absl::StatusOr<std::vector<TokenRecord>> ListTokens() = 0;
  virtual absl::Status DeleteToken(int64_t id) = 0;
  virtual absl::StatusOr<int64_t> CountTokens() = 0;
};

}  // namespace orchard::store
