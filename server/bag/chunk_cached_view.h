// Copyright 2024 Orchard4D authors.
//
// ChunkCachedView: a bag's messages on some topics in time order, as one rosbag::View gives
// them, read through several rosbag::Bag readers of the same file. A reader keeps one
// decompressed chunk. Where the time order goes back and forth between chunks (a bag written
// out of time order: the simulator's odometry at each scan's end, images stamped late), one
// reader decompresses the same chunk again and again, and checks its LZ4 checksum each time.
// Here each message is read by the reader that holds its chunk (BagFileLayout::message_chunks),
// else by the reader used least recently. Every reader's view walks the same index in the same
// order; a message whose views disagree is read by the first reader.
//
// Throws what rosbag throws: call inside RunGuarded (bag_error.h).

#ifndef ORCHARD_SERVER_BAG_CHUNK_CACHED_VIEW_H_
#define ORCHARD_SERVER_BAG_CHUNK_CACHED_VIEW_H_

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "server/bag/bag_file.h"

namespace orchard::bag {

class ChunkCachedView {
 public:
  // `readers` >= 1; 1 reads as one rosbag::View does. Without the layout's message chunks (a
  // format 1.2 bag) one reader is used.
  ChunkCachedView(BagFile& file, const std::vector<std::string>& topics, int readers);
  ChunkCachedView(const ChunkCachedView&) = delete;
  ChunkCachedView& operator=(const ChunkCachedView&) = delete;
  ~ChunkCachedView();

  // Calls `visit` on each message in time order until it returns false.
  void ForEach(const std::function<bool(const rosbag::MessageInstance&)>& visit);

  // Times a reader went to a chunk other than the one it held (each a decompression).
  int64_t chunk_loads() const { return chunk_loads_; }
  int readers() const { return static_cast<int>(views_.size()); }

 private:
  // The chunk of `message` from the layout; -1 when unknown.
  int64_t ChunkOf(const rosbag::MessageInstance& message) const;

  const BagFileLayout& layout_;
  std::vector<std::unique_ptr<rosbag::Bag>> extra_bags_;
  std::vector<std::unique_ptr<rosbag::View>> views_;
  int64_t chunk_loads_ = 0;
};

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_CHUNK_CACHED_VIEW_H_
