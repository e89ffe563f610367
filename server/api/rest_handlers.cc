#include "server/api/rest_handlers.h"

#include <algorithm>
#include <chrono>
#include <thread>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "google/protobuf/descriptor.h"
#include "google/protobuf/util/message_differencer.h"
#include "server/api/http_status.h"
#include "server/api/metrics.h"
#include "server/api/service_core.h"

namespace orchard::api {
namespace {

namespace pb = ::google::protobuf;
using Clock = std::chrono::steady_clock;

// How long one WaitJobChange call of a watch blocks (bounds how long a stream
// outlives Stop()), and how often an unchanged job is re-sent so that a gone
// client is noticed.
constexpr auto kWatchPoll = std::chrono::seconds(1);
constexpr auto kWatchHeartbeat = std::chrono::seconds(15);

template <typename Req>
absl::StatusOr<const Req*> Typed(const RestCall& call) {
  if (call.request == nullptr || call.request->GetDescriptor() != Req::descriptor()) {
    return absl::InternalError(
        absl::StrCat("route ", call.route->Label(), " expects ", Req::descriptor()->full_name()));
  }
  return static_cast<const Req*>(call.request);
}

template <typename Req, typename Resp>
absl::StatusOr<RestReply> Unary(const RestCall& call,
                                absl::StatusOr<Resp> (ServiceCore::*method)(const Principal&,
                                                                            const Req&)) {
  absl::StatusOr<const Req*> request = Typed<Req>(call);
  if (!request.ok()) return request.status();
  if (call.route->response != Resp::descriptor()) {
    return absl::InternalError(
        absl::StrCat("route ", call.route->Label(), " answers ", Resp::descriptor()->full_name()));
  }
  absl::StatusOr<Resp> response = (call.core->*method)(*call.principal, **request);
  if (!response.ok()) return response.status();
  RestReply reply;
  reply.http_status = call.route->success_status;
  reply.body = std::make_unique<Resp>(*std::move(response));
  return reply;
}

void AddUploadHeaders(int64_t committed, int64_t size, RestReply* reply) {
  reply->headers.emplace_back("Upload-Offset", std::to_string(committed));
  reply->headers.emplace_back("Upload-Length", std::to_string(size));
  reply->headers.emplace_back("Cache-Control", "no-store");
}

absl::StatusOr<RestReply> CreateUpload(const RestCall& call) {
  absl::StatusOr<RestReply> reply = Unary(call, &ServiceCore::CreateUpload);
  if (!reply.ok()) return reply;
  const auto& upload = static_cast<const v1::CreateUploadResponse&>(*reply->body).upload();
  reply->headers.emplace_back("Location", absl::StrCat("/v1/", upload.name()));
  AddUploadHeaders(upload.committed_size(), upload.size_bytes(), &*reply);
  return reply;
}

absl::StatusOr<RestReply> GetUpload(const RestCall& call, bool with_body) {
  absl::StatusOr<const v1::QueryWriteStatusRequest*> request =
      Typed<v1::QueryWriteStatusRequest>(call);
  if (!request.ok()) return request.status();
  absl::StatusOr<v1::QueryWriteStatusResponse> status =
      call.core->QueryWriteStatus(*call.principal, **request);
  if (!status.ok()) return status.status();
  RestReply reply;
  AddUploadHeaders(status->committed_size(), status->upload().size_bytes(), &reply);
  if (with_body) reply.body = std::make_unique<v1::QueryWriteStatusResponse>(*std::move(status));
  return reply;
}

std::string MediaType(std::string content_type) {
  const size_t semicolon = content_type.find(';');
  if (semicolon != std::string::npos) content_type.resize(semicolon);
  return absl::AsciiStrToLower(absl::StripAsciiWhitespace(content_type));
}

// Where an upload PATCH writes: checked before its body is read.
struct UploadPosition {
  std::string resource;
  int64_t size = 0;
  int64_t committed = 0;
  bool complete = false;
};

// The PATCH's content type, its Upload-Offset against the committed size, and
// its Content-Length against the bytes left.
absl::StatusOr<UploadPosition> CheckUploadWrite(const RestCall& call) {
  absl::StatusOr<const v1::QueryWriteStatusRequest*> request =
      Typed<v1::QueryWriteStatusRequest>(call);
  if (!request.ok()) return request.status();
  const std::string& wanted = call.route->body_content_type;
  if (!wanted.empty() && MediaType(call.header("Content-Type")) != wanted) {
    return WithHttpStatus(absl::InvalidArgumentError(absl::StrCat(
                              "the body of an upload PATCH must be Content-Type: ", wanted)),
                          415);
  }
  absl::StatusOr<int64_t> offset = ParseLengthHeader("Upload-Offset", call.header("Upload-Offset"));
  if (!offset.ok()) return offset.status();
  absl::StatusOr<v1::QueryWriteStatusResponse> status =
      call.core->QueryWriteStatus(*call.principal, **request);
  if (!status.ok()) return status.status();
  UploadPosition position;
  position.resource = (*request)->resource_name();
  position.size = status->upload().size_bytes();
  position.committed = status->committed_size();
  position.complete = status->complete();
  if (*offset != position.committed) {
    return absl::AbortedError(
        absl::StrCat("Upload-Offset ", *offset, " does not match the committed size ",
                     position.committed, " of ", position.resource, " (HEAD it for the offset)"));
  }
  const std::string length_header = call.header("Content-Length");
  if (!length_header.empty()) {
    absl::StatusOr<int64_t> length = ParseLengthHeader("Content-Length", length_header);
    if (!length.ok()) return length.status();
    if (*length > position.size - position.committed) {
      return absl::InvalidArgumentError(
          absl::StrCat("a body of ", *length, " bytes at offset ", position.committed,
                       " runs past the upload's size of ", position.size, " bytes"));
    }
  }
  return position;
}

// PATCH: the body, split into WriteChunk calls of at most chunk_bytes, at the
// offset the client names (which must be the committed size).
absl::StatusOr<RestReply> WriteUpload(const RestCall& call) {
  absl::StatusOr<UploadPosition> position = CheckUploadWrite(call);
  if (!position.ok()) return position.status();
  const std::string& resource = position->resource;
  const int64_t size = position->size;
  const int64_t committed = position->committed;

  const size_t chunk_bytes = static_cast<size_t>(std::max<int64_t>(call.chunk_bytes, 1));
  std::string buffer;
  int64_t write_offset = committed;
  int64_t accepted = 0;
  bool wrote = false;
  absl::Status failure;
  v1::WriteResponse last;
  auto flush = [&]() -> bool {
    v1::WriteRequest chunk;
    chunk.set_resource_name(resource);
    chunk.set_write_offset(write_offset);
    const int64_t n = static_cast<int64_t>(buffer.size());
    chunk.set_finish_write(write_offset + n == size);
    chunk.set_data(std::move(buffer));
    buffer.clear();
    absl::StatusOr<v1::WriteResponse> written = call.core->WriteChunk(*call.principal, chunk);
    if (!written.ok()) {
      failure = written.status();
      return false;
    }
    write_offset += n;
    accepted += n;
    wrote = true;
    last = *std::move(written);
    return true;
  };
  const bool read_whole = call.read_body([&](const char* data, size_t n) {
    while (n > 0) {
      if (buffer.capacity() < chunk_bytes) buffer.reserve(chunk_bytes);
      const size_t take = std::min(n, chunk_bytes - buffer.size());
      buffer.append(data, take);
      data += take;
      n -= take;
      if (buffer.size() == chunk_bytes && !flush()) return false;
    }
    return true;
  });
  if (failure.ok() &&
      (!buffer.empty() || (!wrote && write_offset == size && !position->complete && read_whole))) {
    // The rest of the body, or the finishing (empty) chunk of an upload whose
    // bytes are all there; after a broken body, what arrived is still kept.
    flush();
  }
  if (call.metrics != nullptr) call.metrics->AddUploadBytes("rest", static_cast<double>(accepted));
  if (!failure.ok()) return failure;
  if (!read_whole) {
    return absl::CancelledError(absl::StrCat("the request body ended early; ", accepted,
                                             " bytes were kept, resume at offset ", write_offset));
  }
  RestReply reply;
  reply.http_status = call.route->success_status;
  AddUploadHeaders(wrote ? last.committed_size() : committed, size, &reply);
  return reply;
}

bool IsTerminal(v1::JobState state) {
  return state == v1::JOB_STATE_SUCCEEDED || state == v1::JOB_STATE_FAILED ||
         state == v1::JOB_STATE_CANCELLED;
}

// GET :watch: the job now, then every change, until a terminal state.
absl::StatusOr<RestReply> WatchJob(const RestCall& call) {
  absl::StatusOr<const v1::WatchJobRequest*> request = Typed<v1::WatchJobRequest>(call);
  if (!request.ok()) return request.status();
  v1::GetJobRequest get;
  get.set_id((*request)->id());
  absl::StatusOr<v1::GetJobResponse> first = call.core->GetJob(*call.principal, get);
  if (!first.ok()) return first.status();

  RestReply reply;
  reply.http_status = call.route->success_status;
  reply.stream = [core = call.core, principal = *call.principal, id = (*request)->id(),
                  stopping = call.stopping, job = first->job()](const LineWriter& write) mutable {
    auto emit = [&write](const v1::Job& j) {
      absl::StatusOr<std::string> text = MessageToJson(j);
      return text.ok() && write(*text);
    };
    if (!emit(job)) return;
    Clock::time_point last_write = Clock::now();
    while (!IsTerminal(job.state()) && (stopping == nullptr || !stopping->load())) {
      const Clock::time_point deadline = Clock::now() + kWatchPoll;
      absl::StatusOr<v1::Job> next = core->WaitJobChange(principal, id, &job, deadline);
      if (!next.ok()) {
        write(ErrorBody(next.status()));
        return;
      }
      const bool changed = !pb::util::MessageDifferencer::Equals(*next, job);
      job = *std::move(next);
      const Clock::time_point now = Clock::now();
      if (changed || now - last_write >= kWatchHeartbeat) {
        if (!emit(job)) return;
        last_write = now;
      } else if (now < deadline) {
        // Never spin, whatever WaitJobChange does.
        std::this_thread::sleep_for(
            std::min<Clock::duration>(deadline - now, std::chrono::milliseconds(100)));
      }
    }
  };
  return reply;
}

}  // namespace

absl::StatusOr<RestReply> HandleRoute(const RestCall& call) {
  if (call.core == nullptr || call.principal == nullptr || call.route == nullptr) {
    return absl::InternalError("incomplete REST call");
  }
  switch (call.route->id) {
    case RouteId::kListOrchards:
      return Unary(call, &ServiceCore::ListOrchards);
    case RouteId::kCreateOrchard:
      return Unary(call, &ServiceCore::CreateOrchard);
    case RouteId::kGetOrchard:
      return Unary(call, &ServiceCore::GetOrchard);
    case RouteId::kImportTrees:
      return Unary(call, &ServiceCore::ImportTrees);
    case RouteId::kListTrees:
      return Unary(call, &ServiceCore::ListTrees);
    case RouteId::kCreateUpload:
      return CreateUpload(call);
    case RouteId::kGetUploadOffset:
      return GetUpload(call, /*with_body=*/false);
    case RouteId::kGetUpload:
      return GetUpload(call, /*with_body=*/true);
    case RouteId::kWriteUpload:
      return WriteUpload(call);
    case RouteId::kCreateSession:
      return Unary(call, &ServiceCore::CreateSession);
    case RouteId::kListSessions:
      return Unary(call, &ServiceCore::ListSessions);
    case RouteId::kGetSession:
      return Unary(call, &ServiceCore::GetSession);
    case RouteId::kDeleteSession:
      return Unary(call, &ServiceCore::DeleteSession);
    case RouteId::kListJobs:
      return Unary(call, &ServiceCore::ListJobs);
    case RouteId::kGetJob:
      return Unary(call, &ServiceCore::GetJob);
    case RouteId::kCancelJob:
      return Unary(call, &ServiceCore::CancelJob);
    case RouteId::kWatchJob:
      return WatchJob(call);
    case RouteId::kGetCounts:
      return Unary(call, &ServiceCore::GetCounts);
    case RouteId::kListFruits:
      return Unary(call, &ServiceCore::ListFruits);
    case RouteId::kExport:
      return Unary(call, &ServiceCore::Export);
    case RouteId::kCreateToken:
      return Unary(call, &ServiceCore::CreateToken);
    case RouteId::kListTokens:
      return Unary(call, &ServiceCore::ListTokens);
    case RouteId::kDeleteToken:
      return Unary(call, &ServiceCore::DeleteToken);
  }
  return absl::InternalError("unknown route");
}

}  // namespace orchard::api
