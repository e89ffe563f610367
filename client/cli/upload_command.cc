// orchard upload BAG... --orchard NAME --date YYYY-MM-DD [--row R] [--wait]
//                [--param key=value]... [--params-file FILE.json]
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "client/cli/bag_uploader.h"
#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/date.h"
#include "client/cli/job_format.h"
#include "client/cli/job_params.h"
#include "client/cli/job_watch.h"
#include "client/cli/output.h"
#include "client/cli/progress_bar.h"
#include "google/protobuf/util/json_util.h"
#include "orchard/v1/orchard.grpc.pb.h"
#include "orchard/v1/session.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct UploadArgs {
  std::vector<std::string> bags;
  std::string orchard;
  std::string date;
  std::string row;
  bool wait = false;
  std::vector<std::string> params;
  std::string params_file;
};

// --params-file and --param as the request's parameters (left unset when none).
void SetParameters(const UploadArgs& args, v1::CreateSessionRequest* request) {
  nlohmann::json params;
  const absl::Status built = BuildJobParameters(args.params, args.params_file, &params);
  if (!built.ok()) {
    if (absl::IsNotFound(built)) throw CliError(std::string(built.message()), "NOT_FOUND");
    throw UsageError(std::string(built.message()));
  }
  if (params.empty()) return;
  const auto status =
      google::protobuf::util::JsonStringToMessage(params.dump(), request->mutable_parameters());
  if (!status.ok()) {
    throw UsageError("job parameters: " + std::string(status.message()));
  }
}

// `upload` creates the orchard when it does not exist yet. A token that may
// not create orchards can still upload into an existing one, so only
// transport and authentication failures stop here.
void EnsureOrchard(const ClientContext& context, const std::string& name) {
  auto stub = v1::OrchardService::NewStub(context.channel());
  v1::CreateOrchardRequest request;
  request.set_name(name);
  request.set_allow_existing(true);
  v1::CreateOrchardResponse response;
  const grpc::Status status = stub->CreateOrchard(context.Unary().get(), request, &response);
  if (status.error_code() == grpc::StatusCode::PERMISSION_DENIED ||
      status.error_code() == grpc::StatusCode::UNIMPLEMENTED) {
    return;
  }
  context.Check(status, "create orchard " + name);
}

int RunUpload(const GlobalOptions& global, const UploadArgs& args) {
  if (!IsValidDate(args.date)) {
    throw UsageError("--date must be a calendar date YYYY-MM-DD, got '" + args.date + "'");
  }
  v1::CreateSessionRequest request;
  SetParameters(args, &request);  // checked before anything is uploaded
  ClientContext context(global);
  EnsureOrchard(context, args.orchard);

  ProgressBar progress(std::cerr, StderrIsTerminal());
  BagUploader uploader(context, args.orchard, &progress);
  request.set_orchard(args.orchard);
  request.set_date(args.date);
  request.set_row(args.row);
  nlohmann::json bags_json = nlohmann::json::array();
  for (const std::string& bag : args.bags) {
    const UploadedBag uploaded = uploader.Upload(bag);
    request.add_uploads(uploaded.upload_name);
    bags_json.push_back({{"file", bag},
                         {"upload", uploaded.upload_name},
                         {"bag", uploaded.bag_id},
                         {"sha256", uploaded.sha256},
                         {"size_bytes", uploaded.size_bytes},
                         {"already_stored", uploaded.already_stored},
                         {"resumes", uploaded.resumes}});
  }

  auto sessions = v1::SessionService::NewStub(context.channel());
  v1::CreateSessionResponse created;
  context.Check(sessions->CreateSession(context.Unary().get(), request, &created),
                "create session");
  const std::string& session_id = created.session().id();
  std::cerr << "session " << session_id << " created; job " << created.job() << " queued\n";

  nlohmann::json out = {{"session", session_id}, {"job", created.job()}};
  int exit_code = kExitOk;
  if (args.wait) {
    const v1::Job job = WatchJobToEnd(context, created.job(), /*quiet=*/false);
    out["state"] = JobStateName(job.state());
    if (job.error().code() != 0 || !job.error().message().empty()) {
      out["error"] = job.error().message();
    }
    exit_code = ReportJobOutcome(job);
  }
  if (global.json) {
    out["bags"] = bags_json;
    PrintJson(out, std::cout);
  } else {
    std::cout << "session " << session_id << "\njob " << created.job() << "\n";
    if (args.wait) std::cout << "state " << out["state"].get<std::string>() << "\n";
  }
  return exit_code;
}

}  // namespace

void AddUploadCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<UploadArgs>();
  CLI::App* cmd = app.add_subcommand(
      "upload", "upload bags (resumable, checksummed) as one session and queue its job");
  cmd->add_option("bags", args->bags, "bag files")->required()->check(CLI::ExistingFile);
  cmd->add_option("--orchard", args->orchard, "orchard name (created if missing)")->required();
  cmd->add_option("--date", args->date, "session date YYYY-MM-DD")->required();
  cmd->add_option("--row", args->row, "orchard row or block of the session");
  cmd->add_flag("--wait", args->wait, "follow the session's job to its end");
  cmd->add_option("--param", args->params,
                  "localization option key=value for this session's job (repeatable; the value "
                  "is JSON when it parses, e.g. false or 0.2, else a string)")
      ->allow_extra_args(false);  // one key=value per --param; a bag after it stays a bag
  cmd->add_option("--params-file", args->params_file,
                  "JSON object of localization options (--param entries override it)")
      ->check(CLI::ExistingFile);
  cmd->callback(
      [&action, &global, args] { action = [&global, args] { return RunUpload(global, *args); }; });
}

}  // namespace orchard::cli
