#pragma once

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "orchard/v1/job.grpc.pb.h"
#include "orchard/v1/orchard.grpc.pb.h"
#include "orchard/v1/query.grpc.pb.h"
#include "orchard/v1/session.grpc.pb.h"
#include "orchard/v1/token.grpc.pb.h"
#include "orchard/v1/upload.grpc.pb.h"

namespace orchard::integration {

namespace v1 = ::orchard::v1;

inline constexpr int64_t kChunkBytes = int64_t{1} << 20;

// Thin helpers over the generated stubs, each call with the given bearer token.
class ApiClient {
 public:
  ApiClient(std::shared_ptr<grpc::Channel> channel, std::string token);

  // Credentials (when a token is set) and a deadline.
  std::unique_ptr<grpc::ClientContext> Context(
      std::chrono::seconds deadline = std::chrono::seconds(30)) const;

  grpc::Status CreateOrchard(const std::string& name);
  grpc::Status CreateUpload(const std::string& orchard, const std::string& path,
                            const std::string& sha256, v1::Upload* upload);
  // Writes bytes [from, to) of `path` in 1 MiB chunks on one stream; sets
  // finish_write on the last chunk when `finish`.
  grpc::Status WriteRange(const v1::Upload& upload, const std::string& path, int64_t from,
                          int64_t to, bool finish, v1::WriteResponse* response);
  // Writes [from, to) without finishing, waits until the server reports `to`
  // committed (at most `wait`), then drops the stream like a lost connection.
  grpc::Status WriteThenDrop(const v1::Upload& upload, const std::string& path, int64_t from,
                             int64_t to, std::chrono::seconds wait);
  grpc::Status QueryWriteStatus(const std::string& name, v1::QueryWriteStatusResponse* out);
  // The whole upload: SHA-256, CreateUpload, Write from the committed size.
  absl::StatusOr<v1::Upload> UploadFile(const std::string& orchard, const std::string& path);

  grpc::Status CreateSession(const std::string& orchard, const std::string& date,
                             const std::vector<std::string>& uploads,
                             v1::CreateSessionResponse* out);
  grpc::Status GetSession(const std::string& id, v1::Session* out);
  grpc::Status ListSessions(const std::string& orchard, std::vector<v1::Session>* out);
  grpc::Status GetJob(const std::string& id, v1::Job* out);
  grpc::Status ListJobs(const std::string& orchard, const std::string& session,
                        std::vector<v1::Job>* out);
  // Polls GetJob until the job is terminal (or `want` when given).
  absl::StatusOr<v1::Job> WaitForJob(const std::string& id, std::chrono::seconds timeout,
                                     v1::JobState want = v1::JOB_STATE_UNSPECIFIED);
  grpc::Status Export(const std::string& orchard, v1::ExportResponse* out);
  grpc::Status CreateToken(v1::Role role, const std::string& orchard, const std::string& name,
                           v1::CreateTokenResponse* out);

  v1::OrchardService::Stub& orchards() { return *orchards_; }
  v1::UploadService::Stub& uploads() { return *uploads_; }
  v1::SessionService::Stub& sessions() { return *sessions_; }
  v1::JobService::Stub& jobs() { return *jobs_; }
  v1::QueryService::Stub& queries() { return *queries_; }
  v1::TokenService::Stub& tokens() { return *tokens_; }

 private:
  std::string token_;
  std::unique_ptr<v1::OrchardService::Stub> orchards_;
  std::unique_ptr<v1::UploadService::Stub> uploads_;
  std::unique_ptr<v1::SessionService::Stub> sessions_;
  std::unique_ptr<v1::JobService::Stub> jobs_;
  std::unique_ptr<v1::QueryService::Stub> queries_;
  std::unique_ptr<v1::TokenService::Stub> tokens_;
};

bool IsTerminal(v1::JobState state);

}  // namespace orchard::integration
