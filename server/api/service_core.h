#pragma once

#include <chrono>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "orchard/v1/job.pb.h"
#include "orchard/v1/orchard.pb.h"
#include "orchard/v1/query.pb.h"
#include "orchard/v1/session.pb.h"
#include "orchard/v1/token.pb.h"
#include "orchard/v1/upload.pb.h"
#include "server/api/principal.h"

namespace orchard::store {
class Store;
class BlobStore;
}  // namespace orchard::store

namespace orchard::jobs {
class JobQueue;
}

namespace orchard::api {

namespace v1 = ::orchard::v1;

struct ServiceLimits {
  int64_t max_upload_bytes = int64_t{64} << 30;
  int64_t max_chunk_bytes = int64_t{1} << 20;
  int64_t min_free_disk_bytes = int64_t{512} << 20;
  int default_page_size = 100;
  int max_page_size = 1000;
};

// The one service core behind both front ends (gRPC and REST): every method
// takes the caller's principal and a request message and returns a response
// message or a status; the front ends only translate transport.
class ServiceCore {
 public:
  ServiceCore(store::Store* store, store::BlobStore* blobs, jobs::JobQueue* queue,
              ServiceLimits limits);

  absl::StatusOr<Principal> Authenticate(absl::string_view bearer_token) const;

  absl::StatusOr<v1::CreateOrchardResponse> CreateOrchard(const Principal& p,
                                                          const v1::CreateOrchardRequest& r);
  absl::StatusOr<v1::GetOrchardResponse> GetOrchard(const Principal& p,
                                                    const v1::GetOrchardRequest& r);
  absl::StatusOr<v1::ListOrchardsResponse> ListOrchards(const Principal& p,
                                                        const v1::ListOrchardsRequest& r);

  // Creates the orchard when it does not exist yet (uploader role).
  absl::StatusOr<v1::ImportTreesResponse> ImportTrees(const Principal& p,
                                                      const v1::ImportTreesRequest& r);
  absl::StatusOr<v1::ListTreesResponse> ListTrees(const Principal& p,
                                                  const v1::ListTreesRequest& r);

  absl::StatusOr<v1::CreateUploadResponse> CreateUpload(const Principal& p,
                                                        const v1::CreateUploadRequest& r);
  // One chunk of an upload; the gRPC Write stream and the REST PATCH both call it.
  absl::StatusOr<v1::WriteResponse> WriteChunk(const Principal& p, const v1::WriteRequest& r);
  absl::StatusOr<v1::QueryWriteStatusResponse> QueryWriteStatus(
      const Principal& p, const v1::QueryWriteStatusRequest& r);

  absl::StatusOr<v1::CreateSessionResponse> CreateSession(const Principal& p,
                                                          const v1::CreateSessionRequest& r);
  absl::StatusOr<v1::GetSessionResponse> GetSession(const Principal& p,
                                                    const v1::GetSessionRequest& r);
  absl::StatusOr<v1::ListSessionsResponse> ListSessions(const Principal& p,
                                                        const v1::ListSessionsRequest& r);
  absl::StatusOr<v1::DeleteSessionResponse> DeleteSession(const Principal& p,
                                                          const v1::DeleteSessionRequest& r);

  absl::StatusOr<v1::GetJobResponse> GetJob(const Principal& p, const v1::GetJobRequest& r);
  absl::StatusOr<v1::ListJobsResponse> ListJobs(const Principal& p, const v1::ListJobsRequest& r);
  absl::StatusOr<v1::CancelJobResponse> CancelJob(const Principal& p,
                                                  const v1::CancelJobRequest& r);
  // Blocks until the job differs from `last` (or is new to the caller) or the
  // deadline passes; returns the current job either way. WatchJob front ends loop on it.
  absl::StatusOr<v1::Job> WaitJobChange(const Principal& p, const std::string& id,
                                        const v1::Job* last,
                                        std::chrono::steady_clock::time_point deadline);

  absl::StatusOr<v1::GetCountsResponse> GetCounts(const Principal& p,
                                                  const v1::GetCountsRequest& r);
  absl::StatusOr<v1::ListFruitsResponse> ListFruits(const Principal& p,
                                                    const v1::ListFruitsRequest& r);
  absl::StatusOr<v1::ExportResponse> Export(const Principal& p, const v1::ExportRequest& r);

  absl::StatusOr<v1::CreateTokenResponse> CreateToken(const Principal& p,
                                                      const v1::CreateTokenRequest& r);
  absl::StatusOr<v1::ListTokensResponse> ListTokens(const Principal& p,
                                                    const v1::ListTokensRequest& r);
  absl::StatusOr<v1::DeleteTokenResponse> DeleteToken(const Principal& p,
                                                      const v1::DeleteTokenRequest& r);

  // Readiness: database migrated and workers running.
  bool Ready() const;

 private:
  store::Store* store_;
  store::BlobStore* blobs_;
  jobs::JobQueue* queue_;
  ServiceLimits limits_;
};

}  // namespace orchard::api
