// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_json.h"

namespace orchard::bag {
namespace {

nlohmann::json TopicToJson(const TopicSummary& topic) {
  return {{"name", topic.name},
          {"type", topic.datatype},
          {"types", topic.datatypes},
          {"connections", topic.connections},
          {"messages", topic.message_count},
          {"first_time", NanosToSeconds(topic.first_time_ns)},
          {"last_time", NanosToSeconds(topic.last_time_ns)},
          {"duration_s", topic.duration_s()},
          {"rate_hz", topic.rate_hz},
          {"max_gap_s", topic.max_gap_s}};
}

nlohmann::json InputToJson(const InputAssessment& input) {
  const PipelineInputSpec& spec = input.spec();
  return {{"input", spec.name},
          {"description", spec.description},
          {"expected_types", spec.accepted_types},
          {"state", InputStateName(input.state)},
          {"profile_topic", input.profile_topic},
          {"topic", input.topic},
          {"type", input.datatype},
          {"substituted", input.substituted},
          {"note", input.note},
          {"messages", input.message_count},
          {"rate_hz", input.rate_hz}};
}

}  // namespace

nlohmann::json ToJson(const BagSummary& summary, const BagAssessment& assessment) {
  nlohmann::json compression = nlohmann::json::array();
  for (const ChunkCompressionStats& stats : summary.compression) {
    compression.push_back({{"name", stats.compression},
                           {"chunks", stats.chunks},
                           {"compressed_bytes", stats.compressed_bytes},
                           {"uncompressed_bytes", stats.uncompressed_bytes}});
  }
  nlohmann::json topics = nlohmann::json::array();
  for (const TopicSummary& topic : summary.topics) {
    topics.push_back(TopicToJson(topic));
  }
  nlohmann::json inputs = nlohmann::json::array();
  for (const InputAssessment& input : assessment.inputs) {
    inputs.push_back(InputToJson(input));
  }
  return {{"path", summary.path},
          {"size_bytes", summary.size_bytes},
          {"version", summary.version},
          {"start_time", NanosToSeconds(summary.start_time_ns)},
          {"end_time", NanosToSeconds(summary.end_time_ns)},
          {"duration_s", summary.duration_s()},
          {"message_count", summary.message_count},
          {"connection_count", summary.connection_count},
          {"chunk_count", summary.chunk_count},
          {"compression", compression},
          {"topics", topics},
          {"processable", assessment.processable},
          {"lidar_source", assessment.lidar_source},
          {"segmentation", assessment.segmentation_source},
          {"inputs", inputs},
          {"ignored_topics", assessment.ignored_topics},
          {"errors", assessment.errors},
          {"warnings", assessment.warnings}};
}

nlohmann::json ErrorToJson(const std::string& path, const absl::Status& status) {
  return {{"path", path},
          {"processable", false},
          {"error",
           {{"code", absl::StatusCodeToString(status.code())},
            {"message", std::string(status.message())}}}};
}

}  // namespace orchard::bag
