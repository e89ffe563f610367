// orchard jobs list | show ID | watch ID | cancel ID
#include <iostream>
#include <map>
#include <memory>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/job_format.h"
#include "client/cli/job_watch.h"
#include "client/cli/output.h"
#include "orchard/v1/job.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct JobsArgs {
  std::string id;
  std::string orchard;
  std::string session;
  std::string state;
  int limit = 0;
};

v1::JobState ParseState(const std::string& name) {
  static const std::map<std::string, v1::JobState> kStates = {
      {"queued", v1::JOB_STATE_QUEUED},
      {"running", v1::JOB_STATE_RUNNING},
      {"succeeded", v1::JOB_STATE_SUCCEEDED},
      {"failed", v1::JOB_STATE_FAILED},
      {"cancelled", v1::JOB_STATE_CANCELLED}};
  const auto it = kStates.find(name);
  return it == kStates.end() ? v1::JOB_STATE_UNSPECIFIED : it->second;
}

int RunList(const GlobalOptions& global, const JobsArgs& args) {
  ClientContext context(global);
  auto stub = v1::JobService::NewStub(context.channel());
  v1::ListJobsRequest request;
  request.set_orchard(args.orchard);
  request.set_session(args.session);
  request.set_state(ParseState(args.state));
  nlohmann::json jobs = nlohmann::json::array();
  Table table(JobTableHeader());
  int count = 0;
  do {
    v1::ListJobsResponse response;
    context.Check(stub->ListJobs(context.Unary().get(), request, &response), "list jobs");
    for (const v1::Job& job : response.jobs()) {
      if (args.limit > 0 && count >= args.limit) break;
      jobs.push_back(JobToJson(job));
      table.AddRow(JobTableRow(job));
      ++count;
    }
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty() && (args.limit <= 0 || count < args.limit));
  if (global.json) {
    PrintJson({{"jobs", jobs}}, std::cout);
  } else {
    table.Print(std::cout);
  }
  return kExitOk;
}

v1::Job GetJob(const ClientContext& context, const std::string& id) {
  auto stub = v1::JobService::NewStub(context.channel());
  v1::GetJobRequest request;
  request.set_id(id);
  v1::GetJobResponse response;
  context.Check(stub->GetJob(context.Unary().get(), request, &response), "get job " + id);
  return response.job();
}

int RunShow(const GlobalOptions& global, const JobsArgs& args) {
  ClientContext context(global);
  const v1::Job job = GetJob(context, args.id);
  if (global.json) {
    PrintJson(JobToJson(job), std::cout);
  } else {
    std::cout << JobDetailText(job);
  }
  return kExitOk;
}

int RunWatch(const GlobalOptions& global, const JobsArgs& args) {
  ClientContext context(global);
  const v1::Job job = WatchJobToEnd(context, args.id, /*quiet=*/false);
  if (global.json) {
    PrintJson(JobToJson(job), std::cout);
  } else {
    std::cout << JobDetailText(job);
  }
  return ReportJobOutcome(job);
}

int RunCancel(const GlobalOptions& global, const JobsArgs& args) {
  ClientContext context(global);
  auto stub = v1::JobService::NewStub(context.channel());
  v1::CancelJobRequest request;
  request.set_id(args.id);
  v1::CancelJobResponse response;
  context.Check(stub->CancelJob(context.Unary().get(), request, &response),
                "cancel job " + args.id);
  if (global.json) {
    PrintJson(JobToJson(response.job()), std::cout);
  } else {
    const v1::Job& job = response.job();
    std::cout << "job " << job.id() << ": " << JobStateName(job.state())
              << (IsTerminal(job.state()) ? "" : " (cancel requested)") << "\n";
  }
  return kExitOk;
}

using JobsRunner = int (*)(const GlobalOptions&, const JobsArgs&);

void Bind(CLI::App* cmd, const GlobalOptions& global, CommandAction& action,
          std::shared_ptr<JobsArgs> args, JobsRunner run) {
  cmd->callback([&action, &global, args, run] {
    action = [&global, args, run] { return run(global, *args); };
  });
}

}  // namespace

void AddJobsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<JobsArgs>();
  CLI::App* jobs = app.add_subcommand("jobs", "job state, progress, errors");
  jobs->require_subcommand(1);

  CLI::App* list = jobs->add_subcommand("list", "list jobs, newest first");
  list->add_option("--orchard", args->orchard, "only this orchard's jobs");
  list->add_option("--session", args->session, "only this session's jobs");
  list->add_option("--state", args->state, "only jobs in this state")
      ->check(CLI::IsMember({"queued", "running", "succeeded", "failed", "cancelled"}));
  list->add_option("--limit", args->limit, "at most this many jobs")->check(CLI::PositiveNumber);
  Bind(list, global, action, args, RunList);

  CLI::App* show = jobs->add_subcommand("show", "one job in detail");
  show->add_option("id", args->id, "job id")->required();
  Bind(show, global, action, args, RunShow);

  CLI::App* watch =
      jobs->add_subcommand("watch", "follow a job to its end (exit 1 unless it succeeds)");
  watch->add_option("id", args->id, "job id")->required();
  Bind(watch, global, action, args, RunWatch);

  CLI::App* cancel = jobs->add_subcommand("cancel", "cancel a queued or running job");
  cancel->add_option("id", args->id, "job id")->required();
  Bind(cancel, global, action, args, RunCancel);
}

}  // namespace orchard::cli
