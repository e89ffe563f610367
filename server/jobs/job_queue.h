#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "server/jobs/job_context.h"
#include "server/store/blob_store.h"
#include "server/store/store.h"

namespace orchard::jobs {

struct JobQueueOptions {
  int workers = 1;
  int64_t lease_ms = 60000;
  int poll_ms = 500;
  // Testing aid: each stage boundary sleeps this long, so a job is reliably
  // running when a test interrupts it.
  int stage_delay_ms = 0;
  // A job running longer than this (seconds, 0: no limit) fails at its next stage boundary or
  // checkpoint, naming the limit, so a runaway job cannot hold its orchard's queue for ever.
  double time_limit_s = 6 * 3600.0;
  absl::Status Validate() const;
};

// Runs a job to its end: stores its own result on success (in one transaction
// with the job's state), returns the failure otherwise.
using JobRunner = std::function<absl::Status(JobContext&)>;

// The persistent queue's workers: claim the oldest queued job with a lease,
// run it, record the outcome. Jobs left running by a dead process are
// re-queued at Start and re-run from a clean state.
class JobQueue {
 public:
  JobQueue(store::Store* store, store::BlobStore* blobs, JobQueueOptions options);
  ~JobQueue();

  void Register(store::JobKind kind, JobRunner runner);
  absl::Status Start();
  // Stops claiming; running jobs stop at their next stage boundary and go back
  // to the queue. Blocks until the workers have exited.
  void Stop();
  bool running() const { return running_.load(); }

  // Wakes workers and watchers (a job was queued or changed).
  void Notify();
  // Blocks until a change after `seen` or the deadline; returns the version now.
  uint64_t WaitForChange(uint64_t seen, std::chrono::steady_clock::time_point deadline);
  uint64_t version() const { return version_.load(); }
  const std::string& owner() const { return owner_; }

 private:
  void WorkerLoop(int index);
  void RunOne(const store::JobRecord& job);

  store::Store* store_;
  store::BlobStore* blobs_;
  JobQueueOptions options_;
  std::string owner_;
  std::map<store::JobKind, JobRunner> runners_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> running_{false};
  std::atomic<uint64_t> version_{0};
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::thread> workers_;
};

}  // namespace orchard::jobs
