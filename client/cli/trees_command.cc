// orchard trees import --orchard NAME FILE.csv [--latlon] [--merge]
// orchard trees list --orchard NAME
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "client/cli/tree_csv.h"
#include "orchard/v1/orchard.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct TreesArgs {
  std::string orchard;
  std::string file;
  bool latlon = false;
  bool merge = false;
};

v1::Tree ToProto(const CsvTree& t) {
  v1::Tree out;
  out.set_id(t.id);
  out.set_row(t.row);
  if (t.x && t.y) {
    out.add_position(*t.x);
    out.add_position(*t.y);
    if (t.z) out.add_position(*t.z);
  }
  if (t.lat && t.lon) {
    out.set_lat(*t.lat);
    out.set_lon(*t.lon);
    out.set_has_latlon(true);
  }
  return out;
}

int RunImport(const GlobalOptions& global, const TreesArgs& args) {
  // The file is checked before the server is contacted.
  absl::StatusOr<std::vector<CsvTree>> trees = ReadTreeCsvFile(args.file, args.latlon);
  if (!trees.ok()) {
    if (absl::IsNotFound(trees.status())) {
      throw CliError(std::string(trees.status().message()), "NOT_FOUND");
    }
    throw UsageError(std::string(trees.status().message()));
  }
  ClientContext context(global);
  auto stub = v1::OrchardService::NewStub(context.channel());
  v1::ImportTreesRequest request;
  request.set_orchard(args.orchard);
  request.set_replace(!args.merge);
  for (const CsvTree& t : *trees) *request.add_trees() = ToProto(t);
  v1::ImportTreesResponse response;
  context.Check(stub->ImportTrees(context.Unary().get(), request, &response), "import trees");
  if (global.json) {
    PrintJson({{"orchard", response.orchard()},
               {"imported", trees->size()},
               {"replace", !args.merge},
               {"tree_count", response.tree_count()}},
              std::cout);
  } else {
    std::cout << "imported " << trees->size() << " trees into orchard " << response.orchard()
              << (args.merge ? " (merged)" : "") << "; it has " << response.tree_count()
              << " trees\n";
  }
  return kExitOk;
}

std::string Coordinate(const v1::Tree& t, int i) {
  return i < t.position_size() ? FormatDouble(t.position(i), 3) : "";
}

int RunList(const GlobalOptions& global, const TreesArgs& args) {
  ClientContext context(global);
  auto stub = v1::OrchardService::NewStub(context.channel());
  v1::ListTreesRequest request;
  request.set_orchard(args.orchard);
  std::vector<v1::Tree> listed;
  do {
    v1::ListTreesResponse response;
    context.Check(stub->ListTrees(context.Unary().get(), request, &response), "list trees");
    listed.insert(listed.end(), response.trees().begin(), response.trees().end());
    request.set_page_token(response.next_page_token());
  } while (!request.page_token().empty());
  if (global.json) {
    nlohmann::json trees = nlohmann::json::array();
    for (const v1::Tree& t : listed) {
      nlohmann::json tree = {
          {"id", t.id()},
          {"row", t.row()},
          {"position", std::vector<double>(t.position().begin(), t.position().end())},
          {"source", t.source()}};
      if (t.has_latlon()) {
        tree["lat"] = t.lat();
        tree["lon"] = t.lon();
      }
      trees.push_back(std::move(tree));
    }
    PrintJson({{"orchard", args.orchard}, {"trees", trees}}, std::cout);
    return kExitOk;
  }
  Table table({"ID", "ROW", "X", "Y", "Z", "LAT", "LON", "SOURCE"});
  for (const v1::Tree& t : listed) {
    table.AddRow({t.id(), t.row(), Coordinate(t, 0), Coordinate(t, 1), Coordinate(t, 2),
                  t.has_latlon() ? FormatDouble(t.lat(), 7) : "",
                  t.has_latlon() ? FormatDouble(t.lon(), 7) : "", t.source()});
  }
  table.Print(std::cout);
  return kExitOk;
}

}  // namespace

void AddTreesCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<TreesArgs>();
  CLI::App* trees = app.add_subcommand("trees", "tree layouts of an orchard");
  trees->require_subcommand(1);

  CLI::App* import = trees->add_subcommand(
      "import",
      "import a tree layout CSV: tree_id,row,x,y[,z] (map frame, metres) or tree_id,row,lat,lon "
      "(header line optional; without one, 4 columns are x,y unless --latlon)");
  import->add_option("--orchard", args->orchard, "orchard name (created if missing)")->required();
  import->add_option("file", args->file, "the CSV file")->required();
  import->add_flag("--latlon", args->latlon,
                   "a 4-column file without header is tree_id,row,lat,lon (WGS84 degrees)");
  import->add_flag("--merge", args->merge,
                   "add to / update the imported layout instead of replacing it (trees not in "
                   "the file are kept)");
  import->callback(
      [&action, &global, args] { action = [&global, args] { return RunImport(global, *args);
};
}  // namespace orchard::cli
);

CLI::App* list = trees->add_subcommand("list", "the orchard's trees (imported and detected)");
list->add_option("--orchard", args->orchard, "orchard name")->required();
list->callback([&action, &global, args] {
  action = [&global, args] { return RunList(global, *args); };
});
}

}  // namespace orchard::cli
