#pragma once

#include <atomic>
#include <chrono>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "server/store/blob_store.h"
#include "server/store/records.h"
#include "server/store/store.h"

namespace orchard::jobs {

// What a running job sees: its record, the store, and stage boundaries where
// cancellation and shutdown are honoured and progress is published.
class JobContext {
 public:
  JobContext(store::JobRecord job, store::Store* store, store::BlobStore* blobs,
             const std::atomic<bool>* stopping, std::string owner, int64_t lease_ms,
             int stage_delay_ms, std::function<void()> on_change, double time_limit_s = 0.0);

  const store::JobRecord& job() const { return job_; }
  store::Store* store() const { return store_; }
  store::BlobStore* blobs() const { return blobs_; }

  // Ends the previous stage's timing and starts `stage`. Returns Cancelled when
  // the job was cancelled, Unavailable when the server is shutting down,
  // DeadlineExceeded when the job has run past its time limit.
  absl::Status BeginStage(const std::string& stage, double fraction, const std::string& message);
  // Progress inside the current stage (no cancellation check).
  void Progress(double fraction, const std::string& message);
  // Inside a long stage: Cancelled / Unavailable / DeadlineExceeded as BeginStage, and renews
  // the lease.
  absl::Status CheckPoint();
  // Closes the current stage's timing; the job's stage seconds so far.
  std::vector<std::pair<std::string, double>> FinishStages();

 private:
  void CloseStage();
  absl::Status CheckTimeLimit(const std::string& where) const;

  store::JobRecord job_;
  store::Store* store_;
  store::BlobStore* blobs_;
  const std::atomic<bool>* stopping_;
  std::string owner_;
  int64_t lease_ms_;
  int stage_delay_ms_;
  std::function<void()> on_change_;
  double time_limit_s_;
  std::chrono::steady_clock::time_point started_;
  std::string stage_;
  std::chrono::steady_clock::time_point stage_start_;
  std::vector<std::pair<std::string, double>> stage_seconds_;
};

}  // namespace orchard::jobs
