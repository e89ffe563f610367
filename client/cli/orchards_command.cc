// orchard orchards list
#include <iostream>
#include <memory>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "orchard/v1/orchard.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

int RunList(const GlobalOptions& global) {
  ClientContext context(global);
  auto stub = v1::OrchardService::NewStub(context.channel());
  v1::ListOrchardsRequest request;
  nlohmann::json orchards = nlohmann::json::array();
  Table table({"NAME", "SESSIONS", "TREES", "CREATED"});
  do {
    v1::ListOrchardsResponse response;
    context.Check(stub->ListOrchards(context.Unary().get(), request, &response), "list orchards");
    for (const v1::Orchard& o : response.orchards()) {
      orchards.push_back({{"name", o.name()},
                          {"session_count", o.session_count()},
                          {"tree_count", o.tree_count()},
                          {"create_time", FormatTimestamp(o.create_time())}});
      table.AddRow({o.name(), std::to_string(o.session_count()), std::to_string(o.tree_count()),
                    FormatTimestamp(o.create_time())});
    }
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  if (global.json) {
    PrintJson({{"orchards", orchards}}, std::cout);
  } else {
    table.Print(std::cout);
  }
  return kExitOk;
}

}  // namespace

void AddOrchardsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  CLI::App* orchards = app.add_subcommand("orchards", "orchards on the server");
  orchards->require_subcommand(1);
  CLI::App* list = orchards->add_subcommand("list", "orchards with session and tree counts");
  list->callback([&action, &global] { action = [&global] { return RunList(global); }; });
}

}  // namespace orchard::cli
