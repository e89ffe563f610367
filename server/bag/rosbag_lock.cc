// Copyright 2024 Orchard4D authors.

#include "server/bag/rosbag_lock.h"

namespace orchard::bag {

std::mutex& RosbagPluginMutex() {
  static std::mutex mutex;
  return mutex;
}

}  // namespace orchard::bag
