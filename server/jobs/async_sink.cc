#include "server/jobs/async_sink.h"

#include <memory>

namespace orchard::jobs {

AsyncSink::AsyncSink(bag::SensorSink* inner, size_t max_queued)
    : inner_(inner), max_queued_(max_queued), worker_([this] { Run(); }) {}

AsyncSink::~AsyncSink() { Close().IgnoreError(); }

absl::Status AsyncSink::Push(std::function<absl::Status()> work) {
  std::unique_lock<std::mutex> lock(mu_);
  changed_.wait(lock, [&] { return queue_.size() < max_queued_ || !error_.ok() || closing_; });
  if (!error_.ok()) return error_;
  if (closing_) return absl::FailedPreconditionError("sink closed");
  queue_.push_back(std::move(work));
  changed_.notify_all();
  return absl::OkStatus();
}

void AsyncSink::Run() {
  while (true) {
    std::function<absl::Status()> work;
    {
      std::unique_lock<std::mutex> lock(mu_);
      changed_.wait(lock, [&] { return !queue_.empty() || closing_; });
      if (queue_.empty()) return;
      work = std::move(queue_.front());
      queue_.pop_front();
      changed_.notify_all();
      if (!error_.ok()) continue;
    }
    absl::Status s = work();
    if (!s.ok()) {
      std::lock_guard<std::mutex> lock(mu_);
      if (error_.ok()) error_ = s;
      changed_.notify_all();
    }
  }
}

absl::Status AsyncSink::Close() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    closing_ = true;
    changed_.notify_all();
  }
  if (worker_.joinable()) worker_.join();
  std::lock_guard<std::mutex> lock(mu_);
  return error_;
}

absl::Status AsyncSink::OnCameraModel(const geometry::CameraModel& camera, double stamp_s) {
  return Push([this, camera, stamp_s] { return inner_->OnCameraModel(camera, stamp_s); });
}

absl::Status AsyncSink::OnStaticTransform(const std::string& parent, const std::string& child,
                                          const geometry::Pose& parent_from_child) {
  return Push([this, parent, child, parent_from_child] {
    return inner_->OnStaticTransform(parent, child, parent_from_child);
  });
}

absl::Status AsyncSink::OnPose(const fusion::PoseSample& pose) {
  return Push([this, pose] { return inner_->OnPose(pose); });
}

absl::Status AsyncSink::OnGps(const bag::GpsFix& fix) {
  return Push([this, fix] { return inner_->OnGps(fix); });
}

absl::Status AsyncSink::OnImu(const bag::ImuSample& imu) {
  return Push([this, imu] { return inner_->OnImu(imu); });
}

absl::Status AsyncSink::OnScan(fusion::LidarScan scan) {
  auto shared = std::make_shared<fusion::LidarScan>(std::move(scan));
  return Push([this, shared] { return inner_->OnScan(std::move(*shared)); });
}

absl::Status AsyncSink::OnFrame(fusion::CameraFrame frame) {
  auto shared = std::make_shared<fusion::CameraFrame>(std::move(frame));
  return Push([this, shared] { return inner_->OnFrame(std::move(*shared)); });
}

}  // namespace orchard::jobs
