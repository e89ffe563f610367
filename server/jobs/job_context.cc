#include "server/jobs/job_context.h"

#include <thread>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "base/status_macros.h"
#include "server/store/sqlite_store.h"
#include "spdlog/spdlog.h"

namespace orchard::jobs {

JobContext::JobContext(store::JobRecord job, store::Store* store, store::BlobStore* blobs,
                       const std::atomic<bool>* stopping, std::string owner, int64_t lease_ms,
                       int stage_delay_ms, std::function<void()> on_change, double time_limit_s)
    : job_(std::move(job)),
      store_(store),
      blobs_(blobs),
      stopping_(stopping),
      owner_(std::move(owner)),
      lease_ms_(lease_ms),
      stage_delay_ms_(stage_delay_ms),
      on_change_(std::move(on_change)),
      time_limit_s_(time_limit_s),
      started_(std::chrono::steady_clock::now()) {}

absl::Status JobContext::CheckTimeLimit(const std::string& where) const {
  if (time_limit_s_ <= 0.0) return absl::OkStatus();
  const double ran_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  if (ran_s <= time_limit_s_) return absl::OkStatus();
  return absl::DeadlineExceededError(absl::StrFormat(
      "job J%d ran past its time limit of %g s (orchardd --job-time-limit-s) %s, after %.1f s",
      job_.id, time_limit_s_, where, ran_s));
}

void JobContext::CloseStage() {
  if (stage_.empty()) return;
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - stage_start_).count();
  stage_seconds_.emplace_back(stage_, s);
  stage_.clear();
}

absl::Status JobContext::BeginStage(const std::string& stage, double fraction,
                                    const std::string& message) {
  CloseStage();
  if (stopping_->load()) {
    return absl::UnavailableError("server is shutting down; the job is re-queued");
  }
  absl::StatusOr<store::JobRecord> now = store_->GetJob(job_.id);
  if (now.ok() && now->cancel_requested) {
    return absl::CancelledError(absl::StrCat("cancelled before stage '", stage, "'"));
  }
  ORCHARD_RETURN_IF_ERROR(CheckTimeLimit(absl::StrCat("before stage '", stage, "'")));
  if (absl::Status s = store_->RenewLease(job_.id, owner_, store::NowMs() + lease_ms_); !s.ok()) {
    return s;
  }
  store_->SetJobProgress(job_.id, stage, fraction, message).IgnoreError();
  spdlog::info("job J{} session S{} stage {} ({:.0f}%): {}", job_.id, job_.session_id.value_or(0),
               stage, fraction * 100, message);
  if (on_change_) on_change_();
  stage_ = stage;
  stage_start_ = std::chrono::steady_clock::now();
  if (stage_delay_ms_ > 0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(stage_delay_ms_));
  }
  return absl::OkStatus();
}

absl::Status JobContext::CheckPoint() {
  if (stopping_->load()) {
    return absl::UnavailableError("server is shutting down; the job is re-queued");
  }
  absl::StatusOr<store::JobRecord> now = store_->GetJob(job_.id);
  if (now.ok() && now->cancel_requested) {
    return absl::CancelledError(absl::StrCat("cancelled during stage '", stage_, "'"));
  }
  ORCHARD_RETURN_IF_ERROR(CheckTimeLimit(absl::StrCat("during stage '", stage_, "'")));
  return store_->RenewLease(job_.id, owner_, store::NowMs() + lease_ms_);
}

void JobContext::Progress(double fraction, const std::string& message) {
  store_->SetJobProgress(job_.id, stage_, fraction, message).IgnoreError();
  if (on_change_) on_change_();
}

std::vector<std::pair<std::string, double>> JobContext::FinishStages() {
  CloseStage();
  return stage_seconds_;
}

}  // namespace orchard::jobs
