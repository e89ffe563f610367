// orchard eval --truth ground_truth.json --export export.json [--batch-size 3] [--gate-m 0.10]:
// local, no server. The paper's metrics (common/metrics) of an export against simulator truth.
#include <algorithm>
#include <iostream>
#include <memory>
#include <string>

#include "client/cli/cli_error.h"
#include "client/cli/commands.h"
#include "client/cli/eval_input_json.h"
#include "client/cli/eval_report_format.h"
#include "metrics/evaluate.h"

namespace orchard::cli {
namespace {

struct EvalArgs {
  std::string truth;
  std::string export_file;
  metrics::EvalOptions options;
  bool alignment_gate_given = false;
  bool no_refine = false;
};

CliError StatusError(const absl::Status& status) {
  return CliError(std::string(status.message()), StatusCodeName(static_cast<int>(status.code())));
}

int RunEval(const GlobalOptions& global, EvalArgs args) {
  metrics::EvalOptions& options = args.options;
  options.match.refine_alignment = !args.no_refine;
  if (!args.alignment_gate_given) {
    options.match.alignment_gate_m = std::max(options.match.alignment_gate_m, options.match.gate_m);
  }
  if (absl::Status s = options.Validate(); !s.ok()) {
    throw UsageError(std::string(s.message()));
  }
  absl::StatusOr<metrics::GroundTruth> truth = ReadGroundTruthFile(args.truth);
  if (!truth.ok()) throw StatusError(truth.status());
  absl::StatusOr<metrics::EstimatedMap> estimate = ReadExportFile(args.export_file);
  if (!estimate.ok()) throw StatusError(estimate.status());
  absl::StatusOr<metrics::EvalReport> report = metrics::Evaluate(*truth, *estimate, options);
  if (!report.ok()) {
    throw CliError(
        args.truth + " vs " + args.export_file + ": " + std::string(report.status().message()),
        StatusCodeName(static_cast<int>(report.status().code())));
  }
  if (global.json) {
    std::cout << EvalReportToJson(*report).dump(2) << std::endl;  // keys in report order
  } else {
    PrintEvalReport(*report, std::cout);
  }
  return kExitOk;
}

}  // namespace

void AddEvalCommand(CLI::App& app, const GlobalOptions& global, CommandAction& action) {
  auto args = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand(
      "eval", "local: the paper's metrics of an export against simulator ground truth");
  cmd->add_option("--truth", args->truth, "ground_truth.json written by orchard-sim")->required();
  cmd->add_option("--export", args->export_file, "orchard export --format json output")->required();
  cmd->add_option("--batch-size", args->options.count.batch_size, "trees per count batch")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--gate-m", args->options.match.gate_m,
                  "matching gate: estimated and true fruits farther apart are never matched")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_option("--alignment-gate-m", args->options.match.alignment_gate_m,
                  "nearest-neighbour gate of the first rigid-alignment round (>= --gate-m)")
      ->check(CLI::PositiveNumber)
      ->capture_default_str()
      ->each([args](const std::string&) { args->alignment_gate_given = true; });
  cmd->add_option("--alignment-iterations", args->options.match.alignment_iterations,
                  "rigid-alignment rounds")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_flag("--no-refine", args->no_refine,
                "match with world_from_odom only (no rigid alignment refinement)");
  cmd->callback(
      [&action, &global, args] { action = [&global, args] { return RunEval(global, *args); }; });
}

}  // namespace orchard::cli
