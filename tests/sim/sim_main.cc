#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>
#include <vector>

#include "knobs.h"
#include "scenario.h"
#include "simulator.h"

int main(int argc, char** argv) {
  using namespace orchard::sim;
  CLI::App app{"orchard-sim: multi-session orchard bags with ground truth"};
  std::string scenario = "tiny";
  uint64_t seed = 1;
  std::string out_dir;
  std::vector<std::string> sets;
  bool list_knobs = false;
  bool quiet = false;
  std::string frames_dir;
  app.add_option("--scenario", scenario, "tiny, row or season")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--out", out_dir, "output directory");
  app.add_option("--set", sets, "override a knob: key=value (repeatable)");
  app.add_flag("--list-knobs", list_knobs, "print the knobs of --scenario with defaults, units");
  app.add_flag("--quiet", quiet, "no progress bar");
  int frames_session = 0;
  app.add_option("--save-frames", frames_dir, "save a few rendered frames (upright PNG) here");
  app.add_option("--frames-session", frames_session, "session whose frames --save-frames saves")
      ->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  absl::StatusOr<SimKnobs> knobs = ScenarioKnobs(scenario);
  if (!knobs.ok()) {
    std::fprintf(stderr, "orchard-sim: %s\n", std::string(knobs.status().message()).c_str());
    return 2;
  }
  for (const std::string& assignment : sets) {
    if (absl::Status status = SetKnob(*knobs, assignment); !status.ok()) {
      std::fprintf(stderr, "orchard-sim: %s\n", std::string(status.message()).c_str());
      return 2;
    }
  }
  if (list_knobs) {
    std::printf("knobs of scenario %s (name, value, unit, meaning):\n%s", scenario.c_str(),
                KnobListing(*knobs).c_str());
    return 0;
  }
  SimOptions options;
  options.scenario = scenario;
  options.seed = seed;
  options.out_dir = out_dir;
  options.knobs = *knobs;
  options.progress = !quiet;
  options.frames_dir = frames_dir;
  options.frames_session = frames_session;
  absl::StatusOr<SimSummary> summary = RunSimulation(options);
  if (!summary.ok()) {
    std::fprintf(stderr, "orchard-sim: %s\n", std::string(summary.status().message()).c_str());
    return 1;
  }
  uint64_t total = 0;
  for (size_t i = 0; i < summary->bags.size(); ++i) {
    std::fprintf(stderr, "%s  %.1f MB\n", summary->bags[i].c_str(), summary->bag_bytes[i] / 1e6);
    total += summary->bag_bytes[i];
  }
  std::fprintf(stderr,
               "scenario %s seed %llu: %zu bags, %.1f MB, %d scans, %d images, %d fruits "
               "(%d observable) over all sessions, %.1f s\n",
               scenario.c_str(), static_cast<unsigned long long>(seed), summary->bags.size(),
               total / 1e6, summary->scans, summary->images, summary->fruits_total,
               summary->fruits_observable, summary->seconds);
  return 0;
}
