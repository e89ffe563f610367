// orchard sessions list [--orchard NAME]
#include <iostream>
#include <memory>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "client/cli/session_format.h"
#include "orchard/v1/session.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct SessionsArgs {
  std::string orchard;
};

int RunList(const GlobalOptions& global, const SessionsArgs& args) {
  ClientContext context(global);
  auto stub = v1::SessionService::NewStub(context.channel());
  v1::ListSessionsRequest request;
  request.set_orchard(args.orchard);
  nlohmann::json sessions = nlohmann::json::array();
  Table table({"ID", "ORCHARD", "DATE", "ROW", "STATE", "FRUITS", "BAGS", "JOB"});
  do {
    v1::ListSessionsResponse response;
    context.Check(stub->ListSessions(context.Unary().get(), request, &response), "list sessions");
    for (const v1::Session& s : response.sessions()) {
      sessions.push_back(SessionToJson(s));
      table.AddRow({s.id(), s.orchard(), s.date(), s.row(), SessionStateName(s.state()),
                    std::to_string(s.fruit_count()), std::to_string(s.bags_size()), s.job()});
    }
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  if (global.json) {
    PrintJson({{"sessions", sessions}}, std::cout);
  } else {
    table.Print(std::cout);
  }
  return kExitOk;
}

}  // namespace

void AddSessionsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<SessionsArgs>();
  CLI::App* sessions = app.add_subcommand("sessions", "sessions of an orchard");
  sessions->require_subcommand(1);
  CLI::App* list = sessions->add_subcommand("list", "sessions with date, state, fruit count");
  list->add_option("--orchard", args->orchard, "orchard name (default: every visible orchard)");
  list->callback(
      [&action, &global, args] { action = [&global, args] { return RunList(global, *args); }; });
}

}  // namespace orchard::cli
