// Copyright 2024 Orchard4D authors.

#include "server/bag/session_topics.h"

#include <algorithm>
#include <map>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "server/bag/bag_assessment.h"
#include "server/bag/pipeline_input.h"

namespace orchard::bag {

std::vector<std::string> SessionTopics::All() const {
  std::vector<std::string> out;
  for (const std::string* topic : {&points, &lidar_packets, &image, &camera_info, &odometry, &masks,
                                   &tf_static, &imu, &imu_packets, &gps}) {
    if (!topic->empty() && std::find(out.begin(), out.end(), *topic) == out.end()) {
      out.push_back(*topic);
    }
  }
  return out;
}

BagSummary MergeSummaries(const std::vector<BagSummary>& bags) {
  BagSummary merged;
  std::vector<std::string> paths;
  std::map<std::string, TopicSummary> topics;
  bool any = false;
  for (const BagSummary& bag : bags) {
    paths.push_back(bag.path);
    merged.size_bytes += bag.size_bytes;
    if (merged.version.empty()) merged.version = bag.version;
    merged.message_count += bag.message_count;
    merged.connection_count += bag.connection_count;
    merged.chunk_count += bag.chunk_count;
    if (bag.message_count > 0) {
      merged.start_time_ns =
          any ? std::min(merged.start_time_ns, bag.start_time_ns) : bag.start_time_ns;
      merged.end_time_ns = any ? std::max(merged.end_time_ns, bag.end_time_ns) : bag.end_time_ns;
      any = true;
    }
    for (const TopicSummary& topic : bag.topics) {
      auto [it, inserted] = topics.emplace(topic.name, topic);
      if (inserted) continue;
      TopicSummary& into = it->second;
      for (const std::string& type : topic.datatypes) {
        if (std::find(into.datatypes.begin(), into.datatypes.end(), type) == into.datatypes.end()) {
          into.datatypes.push_back(type);
        }
      }
      into.connections += topic.connections;
      if (topic.message_count > 0) {
        if (into.message_count == 0) {
          into.first_time_ns = topic.first_time_ns;
          into.last_time_ns = topic.last_time_ns;
        } else {
          into.first_time_ns = std::min(into.first_time_ns, topic.first_time_ns);
          into.last_time_ns = std::max(into.last_time_ns, topic.last_time_ns);
        }
      }
      into.message_count += topic.message_count;
      if (topic.max_gap_s > into.max_gap_s) {
        into.max_gap_s = topic.max_gap_s;
        into.max_gap_start_ns = topic.max_gap_start_ns;
      }
    }
  }
  for (auto& [name, topic] : topics) {
    const double span = topic.duration_s();
    topic.rate_hz = topic.message_count >= 2 && span > 0.0
                        ? static_cast<double>(topic.message_count - 1) / span
                        : 0.0;
    merged.topics.push_back(std::move(topic));
  }
  merged.path = paths.size() == 1 ? paths.front() : absl::StrJoin(paths, ", ");
  return merged;
}

absl::StatusOr<SessionTopics> ResolveSessionTopics(const std::vector<std::string>& bag_paths,
                                                   const SensorProfile& profile, bool require_masks,
                                                   double clock_jump_s, bool poses_from_lidar) {
  SessionTopics out;
  for (const std::string& path : bag_paths) {
    absl::StatusOr<BagSummary> summary = InspectBag(path, profile);
    if (!summary.ok()) return summary.status();
    out.bags.push_back(*std::move(summary));
  }
  for (size_t i = 1; i < out.bags.size(); ++i) {
    const BagSummary& before = out.bags[i - 1];
    const BagSummary& bag = out.bags[i];
    if (before.message_count == 0 || bag.message_count == 0) continue;
    if (NanosToSeconds(bag.start_time_ns - before.end_time_ns) < -clock_jump_s) {
      return absl::InvalidArgumentError(absl::StrFormat(
          "%s starts %.3f s before the previous bag %s ends: the session's bags must be given "
          "in time order and must not overlap",
          bag.path, NanosToSeconds(before.end_time_ns - bag.start_time_ns), before.path));
    }
  }
  const BagAssessment assessment = Assess(MergeSummaries(out.bags), profile, poses_from_lidar);
  if (absl::Status processable = CheckProcessable(assessment); !processable.ok()) {
    return processable;
  }
  if (assessment.lidar_source == "ouster_packets") {
    out.lidar_packets = assessment.TopicFor(PipelineInput::kLidarPackets);
    out.lidar_metadata = assessment.TopicFor(PipelineInput::kLidarMetadata);
  }
  out.points = assessment.TopicFor(PipelineInput::kLidarPoints);
  out.image = assessment.TopicFor(PipelineInput::kImage);
  out.camera_info = assessment.TopicFor(PipelineInput::kCameraInfo);
  out.odometry = assessment.TopicFor(PipelineInput::kOdometry);
  out.masks = assessment.TopicFor(PipelineInput::kMasks);
  out.tf_static = assessment.TopicFor(PipelineInput::kTfStatic);
  out.imu = assessment.TopicFor(PipelineInput::kImu);
  out.imu_packets = assessment.TopicFor(PipelineInput::kImuPackets);
  out.gps = assessment.TopicFor(PipelineInput::kGps);
  if (require_masks && out.masks.empty()) {
    const InputAssessment& masks = assessment.Input(PipelineInput::kMasks);
    return absl::FailedPreconditionError(
        absl::StrCat(assessment.path,
                     " cannot be processed with the \"masks\" segmentation backend: no fruit "
                     "masks (",
                     masks.note.empty() ? "none found" : masks.note, ")"));
  }
  out.warnings = assessment.warnings;
  return out;
}

}  // namespace orchard::bag
