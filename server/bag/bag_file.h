// Copyright 2024 Orchard4D authors.
//
// BagFile: an open ROS1 bag, read only. Open() first walks the file's record
// structure (bag_file_layout.h) so damaged files fail with a clear status
// instead of reaching rosbag, then opens it with rosbag. Everything reading
// from the bag (the inspector here, the session job's streaming frame source
// later) starts from a BagFile and wraps its rosbag calls in RunGuarded().
//
// This header only forward-declares rosbag::Bag; code that builds a
// rosbag::View on bag() includes rosbag itself and belongs in server/bag. The
// rest of the server and the core see plain structs (bag_summary.h).

#ifndef ORCHARD_SERVER_BAG_BAG_FILE_H_
#define ORCHARD_SERVER_BAG_BAG_FILE_H_

#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "server/bag/bag_file_layout.h"

namespace rosbag {
class Bag;
}  // namespace rosbag

namespace orchard::bag {

class BagFile {
 public:
  // Errors as ScanBagFileLayout, plus those rosbag raises (bag_error.h).
  static absl::StatusOr<std::unique_ptr<BagFile>> Open(const std::string& path);

  BagFile(const BagFile&) = delete;
  BagFile& operator=(const BagFile&) = delete;
  ~BagFile();

  const std::string& path() const { return path_; }
  const BagFileLayout& layout() const { return layout_; }
  // For rosbag::View; call its members inside RunGuarded(path(), ...).
  rosbag::Bag& bag() { return *bag_; }

 private:
  BagFile(std::string path, BagFileLayout layout, std::unique_ptr<rosbag::Bag> bag);

  std::string path_;
  BagFileLayout layout_;
  std::unique_ptr<rosbag::Bag> bag_;
};

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_BAG_FILE_H_
