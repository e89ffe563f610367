// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_summary.h"

#include <rosbag/bag.h>
#include <rosbag/query.h>
#include <rosbag/view.h>

#include <algorithm>
#include <map>
#include <memory>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "server/bag/bag_error.h"
#include "server/bag/bag_file.h"

namespace orchard::bag {
namespace {

int64_t ToNanos(const ros::Time& time) { return static_cast<int64_t>(time.toNSec()); }

// Counts, times and gaps of one topic from its index entries.
TopicSummary SummarizeTopic(rosbag::Bag& bag, const std::string& topic,
                            const std::vector<const rosbag::ConnectionInfo*>& connections) {
  TopicSummary summary;
  summary.name = topic;
  summary.connections = static_cast<int>(connections.size());
  for (const rosbag::ConnectionInfo* connection : connections) {
    if (summary.datatype.empty()) summary.datatype = connection->datatype;
    if (std::find(summary.datatypes.begin(), summary.datatypes.end(), connection->datatype) ==
        summary.datatypes.end()) {
      summary.datatypes.push_back(connection->datatype);
    }
  }
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  int64_t previous = 0;
  int64_t gap_start = 0;
  int64_t max_gap = 0;
  for (const rosbag::MessageInstance& message : view) {
    const int64_t time = ToNanos(message.getTime());  // from the index
    if (summary.message_count == 0) {
      summary.first_time_ns = time;
    } else if (time - previous > max_gap) {
      max_gap = time - previous;
      gap_start = previous;
    }
    previous = time;
    ++summary.message_count;
  }
  summary.last_time_ns = previous;
  if (summary.message_count >= 2 && summary.last_time_ns > summary.first_time_ns) {
    summary.rate_hz = static_cast<double>(summary.message_count - 1) / summary.duration_s();
    summary.max_gap_s = NanosToSeconds(max_gap);
    summary.max_gap_start_ns = gap_start;
  }
  return summary;
}

}  // namespace

double TopicSummary::duration_s() const { return NanosToSeconds(last_time_ns - first_time_ns); }

double BagSummary::duration_s() const { return NanosToSeconds(end_time_ns - start_time_ns); }

const TopicSummary* BagSummary::FindTopic(std::string_view name) const {
  for (const TopicSummary& topic : topics) {
    if (topic.name == name) return &topic;
  }
  return nullptr;
}

absl::StatusOr<BagSummary> InspectBag(const std::string& path, const SensorProfile& profile) {
  if (absl::Status valid = profile.Validate(); !valid.ok()) return valid;
  absl::StatusOr<std::unique_ptr<BagFile>> file = BagFile::Open(path);
  if (!file.ok()) return file.status();
  const BagFileLayout& layout = (*file)->layout();

  BagSummary summary;
  summary.path = path;
  summary.size_bytes = layout.file_size;
  summary.version = absl::StrCat(layout.major_version, ".", layout.minor_version);
  summary.connection_count = layout.connection_count;
  summary.chunk_count = layout.chunk_count;
  summary.compression = layout.compression;

  absl::Status read = RunGuarded(path, [&] {
    rosbag::Bag& bag = (*file)->bag();
    rosbag::View all(bag);
    std::map<std::string, std::vector<const rosbag::ConnectionInfo*>> topics;
    for (const rosbag::ConnectionInfo* connection : all.getConnections()) {
      topics[connection->topic].push_back(connection);
    }
    if (!layout.scanned) {
      summary.connection_count = 0;
      for (const auto& [name, connections] : topics) {
        summary.connection_count += connections.size();
      }
    }
    bool any = false;
    for (const auto& [name, connections] : topics) {
      TopicSummary topic = SummarizeTopic(bag, name, connections);
      summary.message_count += topic.message_count;
      if (topic.message_count > 0) {
        summary.start_time_ns =
            any ? std::min(summary.start_time_ns, topic.first_time_ns) : topic.first_time_ns;
        summary.end_time_ns =
            any ? std::max(summary.end_time_ns, topic.last_time_ns) : topic.last_time_ns;
        any = true;
      }
      summary.topics.push_back(std::move(topic));
    }
    return absl::OkStatus();
  });
  if (!read.ok()) return read;
  return summary;
}

}  // namespace orchard::bag
