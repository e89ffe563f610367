#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace orchard::store {

// Bag files under the data dir: partial uploads in uploads/<id>.part, finished
// bags content-addressed in bags/<sha[0:2]>/<sha>.bag (each content stored once).
// Paths are built only from validated integer ids and hex digests.
class BlobStore {
 public:
  static absl::StatusOr<BlobStore> Open(const std::string& data_dir);

  absl::Status WriteAt(int64_t upload_id, int64_t offset, absl::string_view data);
  // Bytes actually on disk for a partial upload (0 when none).
  int64_t PartSize(int64_t upload_id) const;
  // From the digest kept while the chunks arrived in order; re-reads the file
  // when that is not available (e.g. after a restart).
  absl::StatusOr<std::string> PartSha256(int64_t upload_id) const;
  // Makes the part file durable and moves it to its content address; returns
  // the bag's path relative to the data dir.
  absl::StatusOr<std::string> Promote(int64_t upload_id, const std::string& sha256);
  void RemovePart(int64_t upload_id);

  std::string Absolute(const std::string& relative) const;
  int64_t FreeBytes() const;

 private:
  struct RunningDigests;
  explicit BlobStore(std::string data_dir);
  std::string PartPath(int64_t upload_id) const;
  std::string dir_;
  std::shared_ptr<RunningDigests> digests_;
};

bool IsHexSha256(absl::string_view s);
absl::StatusOr<std::string> Sha256OfFile(const std::string& path);

}  // namespace orchard::store
