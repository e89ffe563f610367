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
}

}  // namespace
}  // namespace orchard::integration
