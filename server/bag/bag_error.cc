// Copyright 2024 Orchard4D authors.

#include "server/bag/bag_error.h"

#include <rosbag/exceptions.h>

#include <exception>
#include <new>
#include <stdexcept>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"

namespace orchard::bag {

absl::Status CurrentExceptionToStatus(const std::string& path) {
  try {
    throw;
  } catch (const rosbag::BagUnindexedException& e) {
    return absl::DataLossError(
        absl::StrCat(path, " is truncated or unindexed: the index was never written (", e.what(),
                     "); `rosbag reindex` can rebuild it"));
  } catch (const rosbag::BagIOException& e) {
    if (absl::StrContains(e.what(), "version line")) {
      return absl::InvalidArgumentError(absl::StrCat(path, " is not a ROS1 bag: ", e.what()));
    }
    return absl::DataLossError(absl::StrCat(path, " is corrupt: read error: ", e.what()));
  } catch (const rosbag::BagFormatException& e) {
    return absl::DataLossError(absl::StrCat(path, " is corrupt: ", e.what()));
  } catch (const rosbag::BagException& e) {
    return absl::InvalidArgumentError(absl::StrCat(path, " is not a ROS1 bag: ", e.what()));
  } catch (const ros::Exception& e) {
    return absl::DataLossError(absl::StrCat(path, " is corrupt: ", e.what()));
  } catch (const std::runtime_error& e) {
    // e.g. ros::Time's "Time is out of dual 32-bit range" for a damaged index entry.
    return absl::DataLossError(absl::StrCat(path, " is corrupt or unreadable: ", e.what()));
  } catch (const std::bad_alloc&) {
    return absl::ResourceExhaustedError(
        absl::StrCat(path, ": out of memory while reading the bag"));
  } catch (const std::exception& e) {
    return absl::InternalError(
        absl::StrCat(path, ": unexpected error reading the bag: ", e.what()));
  } catch (...) {
    return absl::UnknownError(absl::StrCat(path, ": unknown error reading the bag"));
  }
}

}  // namespace orchard::bag
