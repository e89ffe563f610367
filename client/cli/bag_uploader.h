#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "client/cli/client_context.h"
#include "client/cli/progress_bar.h"
#include "orchard/v1/upload.grpc.pb.h"

namespace orchard::cli {

struct UploadedBag {
  // "uploads/{id}", for CreateSession.
  std::string upload_name;
  std::string bag_id;
  std::string sha256;
  int64_t size_bytes = 0;
  // Bytes sent in this run (0 when the server had the content already).
  int64_t bytes_sent = 0;
  bool already_stored = false;
  int resumes = 0;
};

struct UploadOptions {
  int64_t chunk_bytes = int64_t{1} << 20;
  // Broken streams resumed via QueryWriteStatus before giving up.
  int max_resumes = 5;
};

// Uploads one file through UploadService: SHA-256 (streamed), CreateUpload,
// Write from the committed offset in chunks; on a broken stream it asks
// QueryWriteStatus and resumes with backoff. Throws CliError on failure.
class BagUploader {
 public:
  BagUploader(const ClientContext& context, std::string orchard, ProgressBar* progress,
              UploadOptions options = {});

  UploadedBag Upload(const std::string& path);

 private:
  // One Write stream from `offset`; returns its status, the response in `out`.
  grpc::Status WriteFrom(const std::string& path, const orchard::v1::Upload& upload, int64_t offset,
                         orchard::v1::WriteResponse* out);
  // The committed size after a broken stream (retrying the query itself).
  orchard::v1::QueryWriteStatusResponse QueryStatus(const std::string& name, int* attempts);

  const ClientContext& context_;
  std::string orchard_;
  ProgressBar* progress_;
  UploadOptions options_;
  std::unique_ptr<orchard::v1::UploadService::Stub> stub_;
};

}  // namespace orchard::cli
