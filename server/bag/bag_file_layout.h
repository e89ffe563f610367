// Copyright 2024 Orchard4D authors.
//
// A bounds-checked walk over the record structure of a ROS1 bag (format 2.0):
// file header, connection and chunk-info records of the index, each chunk's
// header and its index-data records. It reads exactly the records that
// rosbag::Bag reads when it opens a bag (never message payloads), so a file
// that passes it cannot make rosbag allocate or seek past the file; it also
// yields what rosbag does not expose: chunk compression.

#ifndef ORCHARD_SERVER_BAG_BAG_FILE_LAYOUT_H_
#define ORCHARD_SERVER_BAG_BAG_FILE_LAYOUT_H_

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/statusor.h"

namespace orchard::bag {

struct ChunkCompressionStats {
  std::string compression;  // "none", "lz4", "bz2" (as written in the bag)
  uint64_t chunks = 0;
  uint64_t compressed_bytes = 0;    // chunk data as stored
  uint64_t uncompressed_bytes = 0;  // chunk data after decompression
};

struct BagFileLayout {
  uint64_t file_size = 0;
  int major_version = 0;
  int minor_version = 0;
  // False for format 1.2 bags, which are handed to rosbag without a walk.
  bool scanned = false;
  uint64_t index_position = 0;
  uint32_t connection_count = 0;
  uint32_t chunk_count = 0;
  uint64_t indexed_messages = 0;                   // sum of the index-data record counts
  std::vector<ChunkCompressionStats> compression;  // by compression name
  // Where each message is stored: per topic, (bag time in nanoseconds, chunk number in file
  // order), sorted. For reading in time order through several readers (chunk_cached_view.h).
  // Empty for format 1.2 bags and bags of more than 8 million messages.
  std::map<std::string, std::vector<std::pair<int64_t, uint32_t>>> message_chunks;
};

// Errors name `path`: NotFound / PermissionDenied when it cannot be opened,
// InvalidArgument("PATH is not a ROS1 bag: ...") for other files,
// DataLoss("PATH is truncated or unindexed: ...") when the index is missing
// or cut off, DataLoss("PATH is corrupt: ...") for a damaged structure.
absl::StatusOr<BagFileLayout> ScanBagFileLayout(const std::string& path);

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_BAG_FILE_LAYOUT_H_
