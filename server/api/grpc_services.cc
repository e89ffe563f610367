#include "server/api/grpc_services.h"

#include <chrono>
#include <optional>
#include <string>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "orchard/v1/job.grpc.pb.h"
#include "orchard/v1/orchard.grpc.pb.h"
#include "orchard/v1/query.grpc.pb.h"
#include "orchard/v1/session.grpc.pb.h"
#include "orchard/v1/token.grpc.pb.h"
#include "orchard/v1/upload.grpc.pb.h"
#include "server/api/grpc_status.h"

namespace orchard::api {
namespace {

using Clock = std::chrono::steady_clock;

std::string BearerOf(const grpc::ServerContext* ctx) {
  auto it = ctx->client_metadata().find("authorization");
  if (it == ctx->client_metadata().end()) return {};
  std::string v(it->second.data(), it->second.size());
  if (absl::StartsWithIgnoreCase(v, "bearer ")) return v.substr(7);
  return v;
}

// Authenticates, runs `fn`, records metrics; the common shape of every RPC.
class Frontend {
 public:
  Frontend(ServiceCore* core, Metrics* metrics) : core_(core), metrics_(metrics) {}

  template <typename Req, typename Resp, typename Fn>
  grpc::Status Unary(grpc::ServerContext* ctx, const char* method, const Req* req, Resp* resp,
                     Fn fn) {
    return Run(ctx, method, [&](const Principal& p) -> absl::Status {
      absl::StatusOr<Resp> out = fn(p, *req);
      if (!out.ok()) return out.status();
      *resp = std::move(*out);
      return absl::OkStatus();
    });
  }

  template <typename Fn>
  grpc::Status Run(grpc::ServerContext* ctx, const char* method, Fn fn) {
    Clock::time_point start = Clock::now();
    absl::Status s;
    if (ctx->IsCancelled()) {
      s = absl::CancelledError("the call was cancelled or its deadline passed");
    } else {
      absl::StatusOr<Principal> p = core_->Authenticate(BearerOf(ctx));
      s = p.ok() ? fn(*p) : p.status();
    }
    metrics_->ObserveRequest("grpc", method, static_cast<int>(s.code()),
                             std::chrono::duration<double>(Clock::now() - start).count());
    return ToGrpcStatus(s);
  }

  ServiceCore* core() const { return core_; }
  Metrics* metrics() const { return metrics_; }

 private:
  ServiceCore* core_;
  Metrics* metrics_;
};

#define ORCHARD_UNARY(Service, Method)                                          \
  grpc::Status Method(grpc::ServerContext* ctx, const v1::Method##Request* req, \
                      v1::Method##Response* resp) override {                    \
    return fe_.Unary(ctx, "/orchard.v1." #Service "/" #Method, req, resp,       \
                     [this](const Principal& p, const v1::Method##Request& r) { \
                       return fe_.core()->Method(p, r);                         \
                     });                                                        \
  }

class OrchardServiceImpl final : public v1::OrchardService::Service {
 public:
  explicit OrchardServiceImpl(Frontend fe) : fe_(fe) {}
  ORCHARD_UNARY(OrchardService, CreateOrchard)
  ORCHARD_UNARY(OrchardService, GetOrchard)
  ORCHARD_UNARY(OrchardService, ListOrchards)
  ORCHARD_UNARY(OrchardService, ImportTrees)
  ORCHARD_UNARY(OrchardService, ListTrees)

 private:
  Frontend fe_;
};

class SessionServiceImpl final : public v1::SessionService::Service {
 public:
  explicit SessionServiceImpl(Frontend fe) : fe_(fe) {}
  ORCHARD_UNARY(SessionService, CreateSession)
  ORCHARD_UNARY(SessionService, GetSession)
  ORCHARD_UNARY(SessionService, ListSessions)
  ORCHARD_UNARY(SessionService, DeleteSession)

 private:
  Frontend fe_;
};

class QueryServiceImpl final : public v1::QueryService::Service {
 public:
  explicit QueryServiceImpl(Frontend fe) : fe_(fe) {}
  ORCHARD_UNARY(QueryService, GetCounts)
  ORCHARD_UNARY(QueryService, ListFruits)
  ORCHARD_UNARY(QueryService, Export)

 private:
  Frontend fe_;
};

class TokenServiceImpl final : public v1::TokenService::Service {
 public:
  explicit TokenServiceImpl(Frontend fe) : fe_(fe) {}
  ORCHARD_UNARY(TokenService, CreateToken)
  ORCHARD_UNARY(TokenService, ListTokens)
  ORCHARD_UNARY(TokenService, DeleteToken)

 private:
  Frontend fe_;
};

class JobServiceImpl final : public v1::JobService::Service {
 public:
  explicit JobServiceImpl(Frontend fe) : fe_(fe) {}
  ORCHARD_UNARY(JobService, GetJob)
  ORCHARD_UNARY(JobService, ListJobs)
  ORCHARD_UNARY(JobService, CancelJob)

  grpc::Status WatchJob(grpc::ServerContext* ctx, const v1::WatchJobRequest* req,
                        grpc::ServerWriter<v1::WatchJobResponse>* writer) override {
    return fe_.Run(ctx, "/orchard.v1.JobService/WatchJob", [&](const Principal& p) {
      std::optional<v1::Job> last;
      while (!ctx->IsCancelled()) {
        auto deadline = Clock::now() + std::chrono::seconds(1);
        absl::StatusOr<v1::Job> job =
            fe_.core()->WaitJobChange(p, req->id(), last ? &*last : nullptr, deadline);
        if (!job.ok()) return job.status();
        bool changed = !last || job->SerializeAsString() != last->SerializeAsString();
        if (changed) {
          v1::WatchJobResponse resp;
          *resp.mutable_job() = *job;
          if (!writer->Write(resp)) return absl::CancelledError("the watcher went away");
          last = *job;
        }
        if (job->state() == v1::JOB_STATE_SUCCEEDED || job->state() == v1::JOB_STATE_FAILED ||
            job->state() == v1::JOB_STATE_CANCELLED) {
          return absl::OkStatus();
        }
      }
      return absl::CancelledError("the call was cancelled or its deadline passed");
    });
  }

 private:
  Frontend fe_;
};

class UploadServiceImpl final : public v1::UploadService::Service {
 public:
  explicit UploadServiceImpl(Frontend fe) : fe_(fe) {}
  ORCHARD_UNARY(UploadService, CreateUpload)
  ORCHARD_UNARY(UploadService, QueryWriteStatus)

  grpc::Status Write(grpc::ServerContext* ctx, grpc::ServerReader<v1::WriteRequest>* reader,
                     v1::WriteResponse* resp) override {
    return fe_.Run(ctx, "/orchard.v1.UploadService/Write", [&](const Principal& p) {
      v1::WriteRequest chunk;
      bool any = false;
      while (reader->Read(&chunk)) {
        any = true;
        absl::StatusOr<v1::WriteResponse> out = fe_.core()->WriteChunk(p, chunk);
        if (!out.ok()) return out.status();
        fe_.metrics()->AddUploadBytes("grpc", static_cast<double>(chunk.data().size()));
        *resp = std::move(*out);
        if (chunk.finish_write()) return absl::OkStatus();
      }
      if (!any) return absl::InvalidArgumentError("the Write stream carried no chunk");
      // The client half-closed without finish_write: what arrived is committed.
      return absl::OkStatus();
    });
  }

 private:
  Frontend fe_;
};

#undef ORCHARD_UNARY

}  // namespace

std::vector<std::unique_ptr<grpc::Service>> MakeGrpcServices(ServiceCore* core, Metrics* metrics) {
  Frontend fe(core, metrics);
  std::vector<std::unique_ptr<grpc::Service>> out;
  out.push_back(std::make_unique<OrchardServiceImpl>(fe));
  out.push_back(std::make_unique<SessionServiceImpl>(fe));
  out.push_back(std::make_unique<UploadServiceImpl>(fe));
  out.push_back(std::make_unique<JobServiceImpl>(fe));
  out.push_back(std::make_unique<QueryServiceImpl>(fe));
  out.push_back(std::make_unique<TokenServiceImpl>(fe));
  return out;
}

}  // namespace orchard::api
