// orchard counts --orchard NAME [--session ID] [--by tree|row|session]
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "orchard/v1/query.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct CountsArgs {
  std::string orchard;
  std::string session;
  std::string by = "session";
};

v1::CountGroupBy GroupBy(const std::string& by) {
  if (by == "tree") return v1::COUNT_GROUP_BY_TREE;
  if (by == "row") return v1::COUNT_GROUP_BY_ROW;
  return v1::COUNT_GROUP_BY_SESSION;
}

int RunCounts(const GlobalOptions& global, const CountsArgs& args) {
  ClientContext context(global);
  auto stub = v1::QueryService::NewStub(context.channel());
  v1::GetCountsRequest request;
  request.set_orchard(args.orchard);
  request.set_session(args.session);
  request.set_group_by(GroupBy(args.by));
  v1::GetCountsResponse response;
  context.Check(stub->GetCounts(context.Unary().get(), request, &response),
                "counts of " + args.orchard);

  const bool by_row = args.by == "row" || args.by == "tree";
  const bool by_tree = args.by == "tree";
  if (global.json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const v1::CountRow& r : response.rows()) {
      nlohmann::json row = {{"session", r.session()},
                            {"date", r.date()},
                            {"count", r.count()},
                            {"sized", r.sized()},
                            {"mean_diameter_m", r.mean_diameter_m()}};
      if (by_row) row["row"] = r.row();
      if (by_tree) row["tree"] = r.tree();
      rows.push_back(row);
    }
    PrintJson({{"orchard", args.orchard},
               {"group_by", args.by},
               {"total", response.total()},
               {"rows", rows}},
              std::cout);
    return kExitOk;
  }
  std::vector<std::string> header = {"SESSION", "DATE"};
  if (by_row) header.push_back("ROW");
  if (by_tree) header.push_back("TREE");
  header.push_back("COUNT");
  header.push_back("MEAN DIAMETER CM");
  Table table(header);
  for (const v1::CountRow& r : response.rows()) {
    std::vector<std::string> row = {r.session(), r.date()};
    if (by_row) row.push_back(r.row());
    if (by_tree) row.push_back(r.tree().empty() ? "-" : r.tree());
    row.push_back(std::to_string(r.count()));
    char diameter[32];
    std::snprintf(diameter, sizeof(diameter), "%.1f", r.mean_diameter_m() * 100);
    row.push_back(r.sized() > 0 ? diameter : "-");
    table.AddRow(row);
  }
  table.Print(std::cout);
  std::cout << "total " << response.total() << "\n";
  return kExitOk;
}

}  // namespace

void AddCountsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<CountsArgs>();
  CLI::App* cmd = app.add_subcommand("counts", "fruit counts per session, row or tree");
  cmd->add_option("--orchard", args->orchard, "orchard name")->required();
  cmd->add_option("--session", args->session, "only this session");
  cmd->add_option("--by", args->by, "grouping")
      ->check(CLI::IsMember({"tree", "row", "session"}))
      ->capture_default_str();
  cmd->callback(
      [&action, &global, args] { action = [&global, args] { return RunCounts(global, *args); }; });
}

}  // namespace orchard::cli
