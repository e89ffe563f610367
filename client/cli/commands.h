#pragma once

#include <CLI/CLI.hpp>
#include <functional>

#include "client/cli/client_context.h"

namespace orchard::cli {

// What a parsed leaf command runs; returns the exit status or throws CliError.
using CommandAction = std::function<int()>;

// Each command group adds its subcommands to `app`. A leaf's callback stores
// its action in `action`; main runs it after parsing. `global` is read when
// the action runs (after parsing), so it sees the final flag values.
void AddUploadCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddJobsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddSessionsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddOrchardsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddCountsCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddExportCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddInspectCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddEvalCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddTokensCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddSegmentCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);
void AddTreesCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action);

}  // namespace orchard::cli
