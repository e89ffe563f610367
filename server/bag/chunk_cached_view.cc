// Copyright 2024 Orchard4D authors.

#include "server/bag/chunk_cached_view.h"

#include <algorithm>
#include <utility>

#include "server/bag/rosbag_lock.h"

namespace orchard::bag {

ChunkCachedView::ChunkCachedView(BagFile& file, const std::vector<std::string>& topics, int readers)
    : layout_(file.layout()) {
  const int n = layout_.message_chunks.empty() ? 1 : std::max(1, readers);
  views_.push_back(std::make_unique<rosbag::View>(file.bag(), rosbag::TopicQuery(topics)));
  for (int r = 1; r < n; ++r) {
    std::unique_lock<std::mutex> lock(RosbagPluginMutex());
    auto bag = std::make_unique<rosbag::Bag>();
    bag->open(file.path(), rosbag::bagmode::Read);
    lock.unlock();
    views_.push_back(std::make_unique<rosbag::View>(*bag, rosbag::TopicQuery(topics)));
    extra_bags_.push_back(std::move(bag));
  }
}

ChunkCachedView::~ChunkCachedView() {
  views_.clear();
  std::lock_guard<std::mutex> lock(RosbagPluginMutex());
  for (std::unique_ptr<rosbag::Bag>& bag : extra_bags_) {
    try {
      bag->close();
    } catch (...) {
      // Closing a read-only bag only releases the file.
    }
  }
  extra_bags_.clear();
}

int64_t ChunkCachedView::ChunkOf(const rosbag::MessageInstance& message) const {
  auto topic = layout_.message_chunks.find(message.getTopic());
  if (topic == layout_.message_chunks.end()) return -1;
  const int64_t ns = static_cast<int64_t>(message.getTime().toNSec());
  auto it = std::lower_bound(topic->second.begin(), topic->second.end(),
                             std::pair<int64_t, uint32_t>(ns, 0));
  if (it == topic->second.end() || it->first != ns) return -1;
  return it->second;
}

void ChunkCachedView::ForEach(const std::function<bool(const rosbag::MessageInstance&)>& visit) {
  const size_t n = views_.size();
  std::vector<rosbag::View::iterator> at, end;
  for (const std::unique_ptr<rosbag::View>& view : views_) {
    at.push_back(view->begin());
    end.push_back(view->end());
  }
  std::vector<int64_t> held(n, -2);  // chunk each reader holds (-2: none yet)
  std::vector<int64_t> used(n, -1);  // step each reader was last used
  for (int64_t step = 0; at[0] != end[0]; ++step) {
    const rosbag::MessageInstance& first = *at[0];
    const int64_t chunk = ChunkOf(first);
    size_t reader = 0;
    if (n > 1 && chunk >= 0) {
      auto holder = std::find(held.begin(), held.end(), chunk);
      reader = holder != held.end()
                   ? static_cast<size_t>(holder - held.begin())
                   : static_cast<size_t>(std::min_element(used.begin(), used.end()) - used.begin());
      if (at[reader] == end[reader] || at[reader]->getTime() != first.getTime() ||
          at[reader]->getTopic() != first.getTopic()) {
        reader = 0;
      }
    }
    if (held[reader] != chunk || chunk < 0) ++chunk_loads_;
    held[reader] = chunk;
    used[reader] = step;
    if (!visit(*at[reader])) return;
    for (size_t r = 0; r < n; ++r) {
      if (at[r] != end[r]) ++at[r];
    }
  }
}

}  // namespace orchard::bag
