// orchard: the command-line client of orchardd (see INTERFACES.md).
#include <CLI/CLI.hpp>
#include <iostream>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/client_context.h"
#include "client/cli/commands.h"

namespace orchard::cli {
namespace {

void AddGlobalFlags(CLI::App& app, GlobalOptions& global) {
  app.add_option("--server", global.server,
                 "orchardd gRPC address HOST:PORT (default: ORCHARD_SERVER or 127.0.0.1:50051)")
      ->capture_default_str();
  app.add_option("--token", global.token,
                 "API token (default: ORCHARD_TOKEN, then ~/.config/orchard/token)");
  app.add_flag("--json", global.json, "machine-readable output: one JSON document on stdout");
  app.add_option("--timeout", global.timeout_s, "per-RPC deadline in seconds (not for streams)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_flag("--tls", global.tls, "connect with TLS (system roots unless --ca-cert)");
  app.add_option("--ca-cert", global.ca_cert, "PEM file of the CA that signed the server's cert")
      ->check(CLI::ExistingFile);
}

int Run(int argc, char** argv) {
  CLI::App app{"orchard: command-line client for the Orchard4D server (orchardd)", "orchard"};
  // Global flags are accepted after the subcommand too (`orchard jobs list --json`).
  app.fallthrough();
  app.require_subcommand(1);
  GlobalOptions global = DefaultGlobalOptions();
  AddGlobalFlags(app, global);
  CommandAction action;
  AddUploadCommand(app, global, action);
  AddJobsCommand(app, global, action);
  AddSessionsCommand(app, global, action);
  AddOrchardsCommand(app, global, action);
  AddCountsCommand(app, global, action);
  AddExportCommand(app, global, action);
  AddInspectCommand(app, global, action);
  AddEvalCommand(app, global, action);
  AddTokensCommand(app, global, action);
  AddSegmentCommand(app, global, action);
  AddTreesCommand(app, global, action);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    std::cerr << "orchard: error: " << e.what() << "; see orchard --help (INVALID_ARGUMENT)\n";
    return kExitUsage;
  }
  if (!action) {
    std::cerr << "orchard: error: no command given (INVALID_ARGUMENT)\n";
    return kExitUsage;
  }
  try {
    return action();
  } catch (const CliError& e) {
    std::cerr << "orchard: error: " << e.what() << " (" << e.code_name() << ")\n";
    return e.exit_code();
  } catch (const std::exception& e) {
    std::cerr << "orchard: error: " << e.what() << " (INTERNAL)\n";
    return kExitFailure;
  }
}

}  // namespace
}  // namespace orchard::cli

int main(int argc, char** argv) { return orchard::cli::Run(argc, argv); }
