// Copyright 2024 Orchard4D authors.
//
// The one place where exceptions thrown by rosbag (and anything else thrown
// while reading a bag) become absl::Status values that name the file.

#ifndef ORCHARD_SERVER_BAG_BAG_ERROR_H_
#define ORCHARD_SERVER_BAG_BAG_ERROR_H_

#include <string>
#include <utility>

#include "absl/status/status.h"

namespace orchard::bag {

// Converts the exception being handled into a status naming `path`. Call it
// only from inside a catch block.
//   rosbag::BagUnindexedException         -> DataLoss "truncated or unindexed"
//   rosbag::BagFormatException, BagIOException -> DataLoss "corrupt"
//                                   (or InvalidArgument "not a ROS1 bag" when
//                                   the version line is unreadable)
//   other rosbag::BagException            -> InvalidArgument "not a ROS1 bag"
//   other ros::Exception, std::runtime_error -> DataLoss "corrupt"
//   std::bad_alloc                        -> ResourceExhausted
//   anything else                         -> Internal / Unknown
absl::Status CurrentExceptionToStatus(const std::string& path);

// Runs `fn` (returning absl::Status) and converts whatever it throws.
template <typename Fn>
absl::Status RunGuarded(const std::string& path, Fn&& fn) {
  try {
    return std::forward<Fn>(fn)();
  } catch (...) {
    return CurrentExceptionToStatus(path);
  }
}

}  // namespace orchard::bag

#endif  // ORCHARD_SERVER_BAG_BAG_ERROR_H_
