// Copyright 2024 Orchard4D authors.
#pragma once

#include <mutex>

namespace orchard::bag {

// rosbag::Bag loads its encryptor plugin through pluginlib when it is built and opened, and
// unloads it when it is closed and destroyed. pluginlib's class loader keeps process-wide
// registries that are not safe to use from two threads: two jobs opening bags at once crashed
// orchardd with pluginlib::CreateClassException. Every construction, open, close and
// destruction of a rosbag::Bag in the server holds this lock; reading messages does not.
std::mutex& RosbagPluginMutex();

}  // namespace orchard::bag
