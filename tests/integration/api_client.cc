#include "tests/integration/api_client.h"

#include <filesystem>
#include <fstream>
#include <thread>

#include "client/cli/sha256_file.h"

namespace orchard::integration {
namespace {

using std::chrono::steady_clock;

absl::Status ToAbsl(const grpc::Status& s, const std::string& what) {
  if (s.ok()) return absl::OkStatus();
  return absl::Status(static_cast<absl::StatusCode>(s.error_code()),
                      what + ": " + s.error_message());
}

}  // namespace

bool IsTerminal(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

ApiClient::ApiClient(std::shared_ptr<grpc::Channel> channel, std::string token)
    : token_(std::move(token)),
      orchards_(v1::OrchardService::NewStub(channel)),
      uploads_(v1::UploadService::NewStub(channel)),
      sessions_(v1::SessionService::NewStub(channel)),
      jobs_(v1::JobService::NewStub(channel)),
      queries_(v1::QueryService::NewStub(channel)),
      tokens_(v1::TokenService::NewStub(channel)) {}

std::unique_ptr<grpc::ClientContext> ApiClient::Context(std::chrono::seconds deadline) const {
  auto context = std::make_unique<grpc::ClientContext>();
  if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
  context->set_deadline(std::chrono::system_clock::now() + deadline);
  return context;
}

grpc::Status ApiClient::CreateOrchard(const std::string& name) {
  v1::CreateOrchardRequest request;
  request.set_name(name);
  request.set_allow_existing(true);
  v1::CreateOrchardResponse response;
  return orchards_->CreateOrchard(Context().get(), request, &response);
}

grpc::Status ApiClient::CreateUpload(const std::string& orchard, const std::string& path,
                                     const std::string& sha256, v1::Upload* upload) {
  v1::CreateUploadRequest request;
  request.set_orchard(orchard);
  request.set_file_name(std::filesystem::path(path).filename().string());
  request.set_size_bytes(static_cast<int64_t>(std::filesystem::file_size(path)));
  request.set_sha256(sha256);
  v1::CreateUploadResponse response;
  grpc::Status s = uploads_->CreateUpload(Context().get(), request, &response);
  *upload = response.upload();
  return s;
}

grpc::Status ApiClient::WriteRange(const v1::Upload& upload, const std::string& path, int64_t from,
                                   int64_t to, bool finish, v1::WriteResponse* response) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(from);
  auto context = Context(std::chrono::seconds(120));
  auto writer = uploads_->Write(context.get(), response);
  std::string buffer;
  int64_t offset = from;
  do {
    const int64_t n = std::min(kChunkBytes, to - offset);
    buffer.resize(static_cast<size_t>(n));
    in.read(buffer.data(), static_cast<std::streamsize>(n));
    v1::WriteRequest request;
    request.set_resource_name(upload.name());
    request.set_write_offset(offset);
    request.set_data(buffer);
    offset += n;
    request.set_finish_write(finish && offset >= to);
    if (!writer->Write(request)) break;
  } while (offset < to);
  writer->WritesDone();
  return writer->Finish();
}

grpc::Status ApiClient::WriteThenDrop(const v1::Upload& upload, const std::string& path,
                                      int64_t from, int64_t to, std::chrono::seconds wait) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(from);
  auto context = Context(std::chrono::seconds(120));
  v1::WriteResponse response;
  auto writer = uploads_->Write(context.get(), &response);
  std::string buffer;
  for (int64_t offset = from; offset < to;) {
    const int64_t n = std::min(kChunkBytes, to - offset);
    buffer.resize(static_cast<size_t>(n));
    in.read(buffer.data(), static_cast<std::streamsize>(n));
    v1::WriteRequest request;
    request.set_resource_name(upload.name());
    request.set_write_offset(offset);
    request.set_data(buffer);
    offset += n;
    if (!writer->Write(request)) return writer->Finish();
  }
  // Let the server take in what was sent (as a real client's bytes would
  // have been), then break the connection without WritesDone/finish_write.
  const auto deadline = steady_clock::now() + wait;
  while (steady_clock::now() < deadline) {
    v1::QueryWriteStatusResponse status;
    if (QueryWriteStatus(upload.name(), &status).ok() && status.committed_size() >= to) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  context->TryCancel();
  return writer->Finish();
}

grpc::Status ApiClient::QueryWriteStatus(const std::string& name,
                                         v1::QueryWriteStatusResponse* out) {
  v1::QueryWriteStatusRequest request;
  request.set_resource_name(name);
  return uploads_->QueryWriteStatus(Context().get(), request, out);
}

absl::StatusOr<v1::Upload> ApiClient::UploadFile(const std::string& orchard,
                                                 const std::string& path) {
  auto sha = cli::Sha256File(path);
  if (!sha.ok()) return sha.status();
  v1::Upload upload;
  if (auto s = ToAbsl(CreateUpload(orchard, path, *sha, &upload), "CreateUpload"); !s.ok()) {
    return s;
  }
  if (upload.complete()) return upload;
  v1::WriteResponse response;
  if (auto s = ToAbsl(WriteRange(upload, path, upload.committed_size(), upload.size_bytes(),
                                 /*finish=*/true, &response),
                      "Write");
      !s.ok()) {
    return s;
  }
  return response.upload();
}

grpc::Status ApiClient::CreateSession(const std::string& orchard, const std::string& date,
                                      const std::vector<std::string>& uploads,
                                      v1::CreateSessionResponse* out) {
  v1::CreateSessionRequest request;
  request.set_orchard(orchard);
  request.set_date(date);
  for (const auto& u : uploads) request.add_uploads(u);
  return sessions_->CreateSession(Context().get(), request, out);
}

grpc::Status ApiClient::GetSession(const std::string& id, v1::Session* out) {
  v1::GetSessionRequest request;
  request.set_id(id);
  v1::GetSessionResponse response;
  grpc::Status s = sessions_->GetSession(Context().get(), request, &response);
  *out = response.session();
  return s;
}

grpc::Status ApiClient::ListSessions(const std::string& orchard, std::vector<v1::Session>* out) {
  out->clear();
  v1::ListSessionsRequest request;
  request.set_orchard(orchard);
  do {
    v1::ListSessionsResponse response;
    grpc::Status s = sessions_->ListSessions(Context().get(), request, &response);
    if (!s.ok()) return s;
    out->insert(out->end(), response.sessions().begin(), response.sessions().end());
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  return grpc::Status::OK;
}

grpc::Status ApiClient::GetJob(const std::string& id, v1::Job* out) {
  v1::GetJobRequest request;
  request.set_id(id);
  v1::GetJobResponse response;
  grpc::Status s = jobs_->GetJob(Context().get(), request, &response);
  *out = response.job();
  return s;
}

grpc::Status ApiClient::ListJobs(const std::string& orchard, const std::string& session,
                                 std::vector<v1::Job>* out) {
  out->clear();
  v1::ListJobsRequest request;
  request.set_orchard(orchard);
  request.set_session(session);
  do {
    v1::ListJobsResponse response;
    grpc::Status s = jobs_->ListJobs(Context().get(), request, &response);
    if (!s.ok()) return s;
    out->insert(out->end(), response.jobs().begin(), response.jobs().end());
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  return grpc::Status::OK;
}

absl::StatusOr<v1::Job> ApiClient::WaitForJob(const std::string& id, std::chrono::seconds timeout,
                                              v1::JobState want) {
  const auto deadline = steady_clock::now() + timeout;
  v1::Job job;
  while (true) {
    grpc::Status s = GetJob(id, &job);
    if (!s.ok() && s.error_code() != grpc::StatusCode::UNAVAILABLE) {
      return ToAbsl(s, "GetJob " + id);
    }
    if (s.ok()) {
      if (want != v1::JOB_STATE_UNSPECIFIED ? job.state() == want : IsTerminal(job.state())) {
        return job;
      }
      if (want != v1::JOB_STATE_UNSPECIFIED && IsTerminal(job.state())) {
        return absl::FailedPreconditionError("job " + id + " ended as " +
                                             v1::JobState_Name(job.state()) + ": " +
                                             job.error().message());
      }
    }
    if (steady_clock::now() > deadline) {
      return absl::DeadlineExceededError("job " + id + " still " + v1::JobState_Name(job.state()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

grpc::Status ApiClient::Export(const std::string& orchard, v1::ExportResponse* out) {
  v1::ExportRequest request;
  request.set_orchard(orchard);
  return queries_->Export(Context().get(), request, out);
}

grpc::Status ApiClient::CreateToken(v1::Role role, const std::string& orchard,
                                    const std::string& name, v1::CreateTokenResponse* out) {
  v1::CreateTokenRequest request;
  request.set_role(role);
  request.set_orchard(orchard);
  request.set_name(name);
  return tokens_->CreateToken(Context().get(), request, out);
}

}  // namespace orchard::integration
