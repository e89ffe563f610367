// orchard inspect BAG... [--calibration FILE]: local, no server.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "client/cli/commands.h"
#include "server/bag/inspect_report.h"

namespace orchard::cli {
namespace {

struct InspectArgs {
  std::vector<std::string> bags;
  std::string calibration;
};

}  // namespace

void AddInspectCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<InspectArgs>();
  CLI::App* cmd = app.add_subcommand(
      "inspect", "local: what the bags hold and what the pipeline will use or miss");
  cmd->add_option("bags", args->bags, "bag files")->required()->check(CLI::ExistingFile);
  cmd->add_option("--calibration", args->calibration, "rig calibration YAML")
      ->check(CLI::ExistingFile);
  cmd->callback([&action, &global, args] {
    action = [&global, args] {
      return bag::RunInspect(args->bags, args->calibration, global.json, std::cout, std::cerr);
    };
  });
}

}  // namespace orchard::cli
