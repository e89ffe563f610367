// Copyright 2024 Orchard4D authors.
//
// What a ROS1 bag holds, read from its index only (connections and index
// entries; never message payloads), so it is fast for bags of many GB.

#ifndef ORCHARD_SERVER_BAG_BAG_SUMMARY_H_
#define ORCHARD_SERVER_BAG_BAG_SUMMARY_H_

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "absl/status/statusor.h"
#include "server/bag/bag_file_layout.h"
#include "server/bag/sensor_profile.h"

namespace orchard::bag {

// Times are the bag's record times (the index), not message header stamps,
// in nanoseconds since the Unix epoch.
struct TopicSummary {
  std::string name;
  std::string datatype;                // of the topic's first connection
  std::vector<std::string> datatypes;  // all distinct; >1 means mixed types
  int connections = 0;
  uint64_t message_count = 0;
  int64_t first_time_ns = 0;
  int64_t last_time_ns = 0;
  // (count - 1) / (last - first); 0 with fewer than 2 messages or no span.
  double rate_hz = 0.0;
  // Longest time between consecutive messages and the time of the message
  // before it. 0 with fewer than 2 messages.
  double max_gap_s = 0.0;
  int64_t max_gap_start_ns = 0;

  double duration_s() const;
};

struct BagSummary {
  std::string path;
  uint64_t size_bytes = 0;
  std::string version;        // "2.0"
  int64_t start_time_ns = 0;  // 0 when the bag holds no messages
  int64_t end_time_ns = 0;
  uint64_t message_count = 0;
  uint32_t connection_count = 0;
  uint32_t chunk_count = 0;
  std::vector<ChunkCompressionStats> compression;  // empty for format 1.2
  std::vector<TopicSummary> topics;                // sorted by name

  double duration_s() const;
  const TopicSummary* FindTopic(std::string_view name) const;
};

// Reads `path`'s index. Errors name the file: NotFound for a missing file,
// InvalidArgument("PATH is not a ROS1 bag: ...") for other files,
// DataLoss("PATH is truncated or unindexed: ...") / DataLoss("PATH is
// corrupt: ...") for damaged bags, InvalidArgument for an invalid profile.
// Never throws.
absl::StatusOr<BagSummary> InspectBag(const std::string& path, const SensorProfile& profile);

inline double NanosToSeconds(int64_t ns) { return static_cast<double>(ns) * 1e-9; }

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_BAG_SUMMARY_H_
