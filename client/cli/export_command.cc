// orchard export --orchard NAME --format json|csv|geojson|ply --out FILE
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/export_format.h"
#include "client/cli/geo_export.h"
#include "client/cli/output.h"
#include "orchard/v1/query.grpc.pb.h"

namespace orchard::cli {
namespace {

namespace v1 = ::orchard::v1;

struct ExportArgs {
  std::string orchard;
  std::string format = "json";
  std::string out = "-";
};

// Writes through a temporary file and a rename, so a reader never sees half a file.
void WriteAtomically(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << content;
    out.close();
    if (!out) throw CliError("cannot write " + tmp, "PERMISSION_DENIED");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw CliError("cannot write " + path, "PERMISSION_DENIED");
  }
}

int RunExport(const GlobalOptions& global, const ExportArgs& args) {
  ClientContext context(global);
  auto stub = v1::QueryService::NewStub(context.channel());
  v1::ExportRequest request;
  request.set_orchard(args.orchard);
  v1::ExportResponse response;
  context.Check(stub->Export(context.Unary().get(), request, &response), "export " + args.orchard);

  std::ostringstream content;
  if (args.format == "json") {
    content << ExportToJson(response).dump(2) << "\n";
  } else if (args.format == "geojson") {
    absl::StatusOr<GeoJsonExport> geo = ExportToGeoJson(response);
    if (!geo.ok()) throw CliError(std::string(geo.status().message()), "FAILED_PRECONDITION");
    for (const std::string& s : geo->skipped) {
      std::cerr << "warning: session " << s
                << " has no GPS georeference; its fruits are not in the GeoJSON\n";
    }
    content << geo->document.dump(1) << "\n";
  } else if (args.format == "ply") {
    WriteExportPly(response, content);
  } else {
    WriteExportCsv(response, content);
  }
  if (args.out == "-") {
    std::cout << content.str() << std::flush;
    return kExitOk;
  }
  WriteAtomically(args.out, content.str());
  int fruits = 0;
  for (const v1::ExportSession& s : response.sessions()) fruits += s.fruits_size();
  if (global.json) {
    PrintJson({{"out", args.out},
               {"format", args.format},
               {"orchard", response.orchard()},
               {"sessions", response.sessions_size()},
               {"fruits", fruits},
               {"identities", response.identities_size()}},
              std::cout);
  } else {
    std::cout << "wrote " << args.out << ": " << response.sessions_size() << " sessions, " << fruits
              << " fruits, " << response.identities_size() << " identities\n";
  }
  return kExitOk;
}

}  // namespace

void AddExportCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<ExportArgs>();
  CLI::App* cmd = app.add_subcommand("export", "export an orchard's sessions, fruits, identities");
  cmd->add_option("--orchard", args->orchard, "orchard name")->required();
  cmd->add_option("--format", args->format,
                  "json, csv, geojson (WGS84 lon/lat; sessions with GPS only) or ply (point cloud)")
      ->check(CLI::IsMember({"json", "csv", "geojson", "ply"}))
      ->capture_default_str();
  cmd->add_option("--out", args->out, "output file ('-': stdout)")->capture_default_str();
  cmd->callback(
      [&action, &global, args] { action = [&global, args] { return RunExport(global, *args); }; });
}

}  // namespace orchard::cli
