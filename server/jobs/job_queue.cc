#include "server/jobs/job_queue.h"

#include <unistd.h>

#include <exception>
#include <new>
#include <random>

#include "absl/strings/str_cat.h"
#include "server/store/sqlite_store.h"
#include "spdlog/spdlog.h"

namespace orchard::jobs {
namespace {

std::string MakeOwnerId() {
  std::random_device rd;
  return absl::StrCat("orchardd-", getpid(), "-", rd() % 1000000);
}

// A runner converts its libraries' exceptions where they are thrown; one that escapes fails the
// job with its message instead of ending the process.
absl::Status RunGuardedJob(const JobRunner& runner, JobContext& ctx) {
  try {
    return runner(ctx);
  } catch (const std::bad_alloc&) {
    return absl::ResourceExhaustedError("out of memory");
  } catch (const std::exception& e) {
    return absl::InternalError(absl::StrCat("unexpected error: ", e.what()));
  } catch (...) {
    return absl::UnknownError("unexpected error of an unknown type");
  }
}

}  // namespace

absl::Status JobQueueOptions::Validate() const {
  if (workers < 1 || workers > 64) return absl::InvalidArgumentError("workers must be 1..64");
  if (lease_ms < 1000) return absl::InvalidArgumentError("lease_ms must be >= 1000");
  if (poll_ms < 10) return absl::InvalidArgumentError("poll_ms must be >= 10");
  if (stage_delay_ms < 0) return absl::InvalidArgumentError("stage_delay_ms must be >= 0");
  if (!(time_limit_s >= 0.0)) return absl::InvalidArgumentError("time_limit_s must be >= 0");
  return absl::OkStatus();
}

JobQueue::JobQueue(store::Store* store, store::BlobStore* blobs, JobQueueOptions options)
    : store_(store), blobs_(blobs), options_(options), owner_(MakeOwnerId()) {}

JobQueue::~JobQueue() { Stop(); }

void JobQueue::Register(store::JobKind kind, JobRunner runner) {
  runners_[kind] = std::move(runner);
}

absl::Status JobQueue::Start() {
  if (absl::Status s = options_.Validate(); !s.ok()) return s;
  absl::StatusOr<int> requeued = store_->RequeueAbandonedJobs(owner_, store::NowMs());
  if (!requeued.ok()) return requeued.status();
  if (*requeued > 0) spdlog::warn("re-queued {} job(s) interrupted by an earlier stop", *requeued);
  stopping_ = false;
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this, i] { WorkerLoop(i); });
  running_ = true;
  return absl::OkStatus();
}

void JobQueue::Stop() {
  if (workers_.empty()) return;
  stopping_ = true;
  Notify();
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  running_ = false;
}

void JobQueue::Notify() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    ++version_;
  }
  cv_.notify_all();
}

uint64_t JobQueue::WaitForChange(uint64_t seen, std::chrono::steady_clock::time_point deadline) {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait_until(lock, deadline, [&] { return version_.load() != seen || stopping_.load(); });
  return version_.load();
}

void JobQueue::WorkerLoop(int index) {
  while (!stopping_) {
    absl::StatusOr<std::optional<store::JobRecord>> job =
        store_->ClaimNextJob(owner_, store::NowMs() + options_.lease_ms);
    if (!job.ok()) {
      spdlog::error("worker {}: claiming a job failed: {}", index, job.status().ToString());
    } else if (job->has_value()) {
      Notify();
      RunOne(**job);
      Notify();
      continue;
    }
    std::unique_lock<std::mutex> lock(mu_);
    uint64_t seen = version_.load();
    cv_.wait_for(lock, std::chrono::milliseconds(options_.poll_ms),
                 [&] { return version_.load() != seen || stopping_.load(); });
  }
}

void JobQueue::RunOne(const store::JobRecord& job) {
  spdlog::info("job J{} ({}) session S{} started, attempt {}", job.id, store::ToString(job.kind),
               job.session_id.value_or(0), job.attempts);
  auto it = runners_.find(job.kind);
  absl::Status s = it == runners_.end() ? absl::UnimplementedError(absl::StrCat(
                                              "no runner for job kind ", store::ToString(job.kind)))
                                        : absl::OkStatus();
  if (s.ok()) {
    JobContext ctx(
        job, store_, blobs_, &stopping_, owner_, options_.lease_ms, options_.stage_delay_ms,
        [this] { Notify(); }, options_.time_limit_s);
    s = RunGuardedJob(it->second, ctx);
  }
  if (s.ok()) {
    spdlog::info("job J{} succeeded", job.id);
    return;
  }
  absl::Status recorded;
  if (absl::IsUnavailable(s) && stopping_) {
    spdlog::info("job J{} checkpointed for shutdown: {}", job.id, std::string(s.message()));
    recorded = store_->ReleaseJob(job.id, "re-queued at server shutdown");
  } else if (absl::IsCancelled(s)) {
    spdlog::info("job J{} cancelled: {}", job.id, std::string(s.message()));
    recorded = store_->FinishJob(job.id, store::JobState::kCancelled, static_cast<int>(s.code()),
                                 std::string(s.message()), "{}");
  } else {
    spdlog::warn("job J{} failed: {}", job.id, s.ToString());
    recorded = store_->FinishJob(job.id, store::JobState::kFailed, static_cast<int>(s.code()),
                                 std::string(s.message()), "{}");
  }
  if (!recorded.ok())
    spdlog::error("job J{}: recording its end failed: {}", job.id, recorded.ToString());
}

}  // namespace orchard::jobs
