// Copyright 2024 Orchard4D authors.
//
// Whether the session pipeline can run on a bag, judged from its summary: for
// each pipeline input (pipeline_input.h) the topic it will read, or why it is
// missing or unusable; warnings about what will be degraded; and the errors
// that make the bag unprocessable. The pipeline needs a LiDAR source
// (PointCloud2, or Ouster packets with their metadata), camera images and
// poses (nav_msgs/Odometry).

#ifndef ORCHARD_SERVER_BAG_BAG_ASSESSMENT_H_
#define ORCHARD_SERVER_BAG_BAG_ASSESSMENT_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "server/bag/bag_summary.h"
#include "server/bag/pipeline_input.h"
#include "server/bag/sensor_profile.h"

namespace orchard::bag {

enum class InputState {
  kUsed,      // the pipeline reads `topic`
  kUnused,    // present and readable, but another source is used instead
  kMissing,   // no topic for it
  kUnusable,  // a topic exists but cannot be used (`note` says why)
  kDisabled,  // the sensor profile names no topic for it
};
const char* InputStateName(InputState state);  // "used", "missing", ...

struct InputAssessment {
  PipelineInput input = PipelineInput::kLidarPoints;
  InputState state = InputState::kMissing;
  std::string profile_topic;  // the topic the sensor profile names
  std::string topic;          // the topic read (kUsed/kUnused), else the bad one
  std::string datatype;       // of `topic`
  bool substituted = false;   // `topic` was found by discovery, not the profile
  // For people: why missing or unusable; for a substituted topic, why the
  // profile topic was not used.
  std::string note;
  uint64_t message_count = 0;
  double rate_hz = 0.0;

  const PipelineInputSpec& spec() const { return SpecFor(input); }
};

struct BagAssessment {
  std::string path;
  bool processable = false;
  std::string lidar_source;                 // "points", "ouster_packets" or ""
  std::string segmentation_source;          // "masks" or "builtin"
  std::vector<InputAssessment> inputs;      // PipelineInputSpecs() order
  std::vector<std::string> ignored_topics;  // in the bag, not read
  std::vector<std::string> errors;          // each makes the bag unprocessable
  std::vector<std::string> warnings;        // processing degrades or needs care

  const InputAssessment& Input(PipelineInput input) const;
  // The topic the pipeline reads for `input`, or "" when it reads none.
  const std::string& TopicFor(PipelineInput input) const;
};

// `profile` should be valid (InspectBag checks it). `poses_from_lidar`: the job computes the
// poses with the built-in LiDAR odometry, so an odometry topic is not needed (and not read).
BagAssessment Assess(const BagSummary& summary, const SensorProfile& profile,
                     bool poses_from_lidar = false);

// OK when processable, else FailedPrecondition("PATH cannot be processed:
// ERROR; ERROR") naming the missing topics and their expected types.
absl::Status CheckProcessable(const BagAssessment& assessment);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_BAG_ASSESSMENT_H_
