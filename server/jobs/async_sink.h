#pragma once

// Runs a SensorSink on its own thread behind a bounded queue, so bag reading and decoding
// (the caller's thread) overlap with the pipeline's work. The first error of the inner sink is
// returned by the next call and by Close(); after it, messages are dropped.

#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>

#include "server/bag/frame_source.h"

namespace orchard::jobs {

class AsyncSink : public bag::SensorSink {
 public:
  AsyncSink(bag::SensorSink* inner, size_t max_queued);
  ~AsyncSink() override;

  absl::Status OnCameraModel(const geometry::CameraModel& camera, double stamp_s) override;
  absl::Status OnStaticTransform(const std::string& parent, const std::string& child,
                                 const geometry::Pose& parent_from_child) override;
  absl::Status OnPose(const fusion::PoseSample& pose) override;
  absl::Status OnScan(fusion::LidarScan scan) override;
  absl::Status OnGps(const bag::GpsFix& fix) override;
  absl::Status OnImu(const bag::ImuSample& imu) override;
  absl::Status OnFrame(fusion::CameraFrame frame) override;

  // Waits until the queue is drained and the worker stopped; the inner sink's first error.
  absl::Status Close();

 private:
  absl::Status Push(std::function<absl::Status()> work);
  void Run();

  bag::SensorSink* inner_;
  size_t max_queued_;
  std::mutex mu_;
  std::condition_variable changed_;
  std::deque<std::function<absl::Status()>> queue_;
  bool closing_ = false;
  absl::Status error_;
  std::thread worker_;
};

}  // namespace orchard::jobs
