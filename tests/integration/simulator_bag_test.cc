// Simulator bags (orchard-sim --scenario tiny) through the CLI and the server.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

using nlohmann::json;

class SimulatorBagTest : public ServerTest {};

// The tiny scenario (3 trees, ~60 observable fruits per session) with its simulated detector's
// masks. Bounds are looser than the accuracy targets of the row/season benchmark (BENCHMARK.md):
// one miscounted fruit is already 1.5 % here.
constexpr double kMaxCountErrorPercent = 10.0;
constexpr double kMaxMedianPositionErrorM = 0.03;
constexpr double kMaxSizeMaeCm = 1.0;

TEST_F(SimulatorBagTest, TinyScenarioSessionsAreProcessed) {
  const std::string out = ScratchFile("sim");
  const CliResult sim =
      RunProgram({ORCHARD_SIM_PATH, "--scenario", "tiny", "--seed", "1", "--out", out}, {},
                 std::chrono::seconds(300));
  ASSERT_EQ(sim.exit_code, 0) << Describe(sim);
  std::ifstream truth_file(out + "/ground_truth.json");
  const json truth = json::parse(truth_file);
  ASSERT_EQ(truth["sessions"].size(), 2u);

  std::set<std::string> dates;
  for (const json& session : truth["sessions"]) {
    std::vector<std::string> args = {"--json", "upload"};
    for (const json& bag : session["bags"]) args.push_back(out + "/" + bag.get<std::string>());
    const std::string date = session["date"];
    dates.insert(date);
    args.insert(args.end(), {"--orchard", "tiny", "--date", date, "--wait"});
    const CliResult up = RunCliAgainst(*server_, args);
    ASSERT_EQ(up.exit_code, 0) << Describe(up);
    const json result = json::parse(up.out);
    EXPECT_EQ(result["state"], "succeeded");
    EXPECT_EQ(result["bags"].size(), session["bags"].size());
  }

  const CliResult listed =
      RunCliAgainst(*server_, {"--json", "sessions", "list", "--orchard", "tiny"});
  ASSERT_EQ(listed.exit_code, 0) << Describe(listed);
  const json sessions = json::parse(listed.out)["sessions"];
  ASSERT_EQ(sessions.size(), 2u);
  std::set<std::string> listed_dates;
  for (const json& s : sessions) {
    listed_dates.insert(s["date"].get<std::string>());
    EXPECT_EQ(s["state"], "done");
  }
  EXPECT_EQ(listed_dates, dates);

  // The fruits the server found, scored against the simulator's ground truth.
  const std::string exported = ScratchFile("export.json");
  const CliResult exp = RunCliAgainst(
      *server_, {"export", "--orchard", "tiny", "--format", "json", "--out", exported});
  ASSERT_EQ(exp.exit_code, 0) << Describe(exp);
  const CliResult eval = RunProgram({ORCHARD_CLI_PATH, "--json", "eval", "--truth",
                                     out + "/ground_truth.json", "--export", exported},
                                    {}, std::chrono::seconds(120));
  ASSERT_EQ(eval.exit_code, 0) << Describe(eval);
  const json report = json::parse(eval.out);
  ASSERT_EQ(report["sessions"].size(), 2u);
  for (const json& s : report["sessions"]) {
    SCOPED_TRACE(s["date"].get<std::string>());
    const json& count = s["count"];
    EXPECT_GT(count["estimated"].get<int>(), 0);
    EXPECT_LE(count["abs_error_percent"].get<double>(), kMaxCountErrorPercent) << s.dump();
    EXPECT_LE(s["position_error_m"]["median"].get<double>(), kMaxMedianPositionErrorM);
    EXPECT_LE(s["size_abs_error_cm"]["mean"].get<double>(), kMaxSizeMaeCm);
    EXPECT_GE(s["matching"]["matched"].get<int>(), count["estimated"].get<int>() * 8 / 10);
    EXPECT_EQ(s["estimated_without_tree"].get<int>(), 0);
  }
}

}  // namespace
}  // namespace orchard::integration
