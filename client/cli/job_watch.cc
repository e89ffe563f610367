#include "client/cli/job_watch.h"

#include <chrono>
#include <iostream>
#include <thread>

#include "client/cli/cli_error.h"
#include "client/cli/job_format.h"
#include "client/cli/output.h"
#include "client/cli/progress_bar.h"
#include "orchard/v1/job.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

constexpr int kMaxReconnects = 5;

bool Retryable(grpc::StatusCode code) {
  return code == grpc::StatusCode::UNAVAILABLE || code == grpc::StatusCode::UNKNOWN ||
         code == grpc::StatusCode::INTERNAL || code == grpc::StatusCode::ABORTED;
}

// Prints a line whenever the stage or state changes (and, on a terminal,
// redraws the fraction in place).
class JobProgressPrinter {
 public:
  explicit JobProgressPrinter(bool quiet) : quiet_(quiet), interactive_(StderrIsTerminal()) {}
  ~JobProgressPrinter() { EndLine(); }

  void Show(const v1::Job& job) {
    if (quiet_) return;
    const std::string key = JobStateName(job.state()) + "/" + job.progress().stage();
    const std::string text =
        "job " + job.id() + ": " + JobStateName(job.state()) +
        (job.progress().stage().empty() ? "" : " " + job.progress().stage()) + " " +
        FormatDouble(job.progress().fraction() * 100.0, 0) + "%" +
        (job.progress().message().empty() ? "" : " " + job.progress().message());
    if (interactive_) {
      std::cerr << "\r\033[K" << text << std::flush;
      in_line_ = true;
      if (key != last_key_) {
        std::cerr << "\n";
        in_line_ = false;
      }
    } else if (key != last_key_) {
      std::cerr << text << "\n";
    }
    last_key_ = key;
  }

 private:
  void EndLine() {
    if (in_line_) std::cerr << "\n";
    in_line_ = false;
  }

  bool quiet_;
  bool interactive_;
  bool in_line_ = false;
  std::string last_key_;
};

}  // namespace

v1::Job WatchJobToEnd(const ClientContext& context, const std::string& job_id, bool quiet) {
  auto stub = v1::JobService::NewStub(context.channel());
  JobProgressPrinter printer(quiet);
  v1::Job last;
  bool have_last = false;
  int reconnects = 0;
  auto backoff = std::chrono::milliseconds(500);
  while (true) {
    auto rpc_context = context.Stream();
    v1::WatchJobRequest request;
    request.set_id(job_id);
    auto reader = stub->WatchJob(rpc_context.get(), request);
    v1::WatchJobResponse response;
    while (reader->Read(&response)) {
      last = response.job();
      have_last = true;
      printer.Show(last);
      if (IsTerminal(last.state())) {
        rpc_context->TryCancel();
        reader->Finish().ok();
        return last;
      }
    }
    const grpc::Status status = reader->Finish();
    // A clean end before a terminal state (e.g. the server is shutting down)
    // and transport failures are both worth another look.
    if (!status.ok() && !Retryable(status.error_code())) {
      context.Check(status, "watch job " + job_id);
    }
    if (++reconnects > kMaxReconnects) {
      if (!status.ok()) context.Check(status, "watch job " + job_id);
      throw CliError("watch job " + job_id + ": stream ended before the job finished" +
                         (have_last ? " (last state " + JobStateName(last.state()) + ")" : ""),
                     "UNAVAILABLE");
    }
    std::this_thread::sleep_for(backoff);
    backoff = std::min(backoff * 2, std::chrono::milliseconds(4000));
  }
}

int ReportJobOutcome(const v1::Job& job) {
  if (job.state() == v1::JOB_STATE_SUCCEEDED) {
    const auto& fields = job.result().fields();
    if (auto it = fields.find("warnings"); it != fields.end() && it->second.has_list_value()) {
      for (const google::protobuf::Value& w : it->second.list_value().values()) {
        if (w.has_string_value()) {
          std::cerr << "orchard: warning: job " << job.id() << ": " << w.string_value() << "\n";
        }
      }
    }
    return kExitOk;
  }
  const int code = job.error().code() != 0 ? job.error().code()
                   : job.state() == v1::JOB_STATE_CANCELLED
                       ? static_cast<int>(grpc::StatusCode::CANCELLED)
                       : static_cast<int>(grpc::StatusCode::UNKNOWN);
  std::cerr << "orchard: error: " << JobFailureText(job) << " (" << StatusCodeName(code) << ")\n";
  return kExitFailure;
}

}  // namespace orchard::cli
