// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_file.h"

#include <rosbag/bag.h>

#include <utility>

#include "absl/status/status.h"
#include "server/bag/bag_error.h"
#include "server/bag/rosbag_lock.h"

namespace orchard::bag {

BagFile::BagFile(std::string path, BagFileLayout layout, std::unique_ptr<rosbag::Bag> bag)
    : path_(std::move(path)), layout_(std::move(layout)), bag_(std::move(bag)) {}

BagFile::~BagFile() {
  std::lock_guard<std::mutex> lock(RosbagPluginMutex());
  try {
    bag_->close();
  } catch (...) {
    // Closing a read-only bag only releases the file; nothing to report.
  }
  bag_.reset();
}

absl::StatusOr<std::unique_ptr<BagFile>> BagFile::Open(const std::string& path) {
  absl::StatusOr<BagFileLayout> layout = ScanBagFileLayout(path);
  if (!layout.ok()) return layout.status();
  std::unique_lock<std::mutex> lock(RosbagPluginMutex());
  auto bag = std::make_unique<rosbag::Bag>();
  absl::Status opened = RunGuarded(path, [&] {
    bag->open(path, rosbag::bagmode::Read);
    return absl::OkStatus();
  });
  if (!opened.ok()) {
    bag.reset();
    return opened;
  }
  lock.unlock();
  return std::unique_ptr<BagFile>(new BagFile(path, *std::move(layout), std::move(bag)));
}

}  // namespace orchard::bag
