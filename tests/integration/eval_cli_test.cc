// `orchard eval` end to end: the real binary on the hand-made pair in eval_data/, whose every
// number is worked out below, and on broken inputs (one-line errors naming the file and field).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/unit/store/temp_dir.h"

namespace orchard::integration {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::StartsWith;

const std::string kTruth = std::string(EVAL_DATA_DIR) + "/ground_truth.json";
const std::string kExport = std::string(EVAL_DATA_DIR) + "/export.json";

struct ProgramRun {
  int exit_code = -1;
  std::string out, err;
};

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class EvalCliTest : public ::testing::Test {
 protected:
  std::string File(const std::string& name) const { return dir_.File(name); }
  std::string Write(const std::string& name, const std::string& content) const {
    std::ofstream(File(name), std::ios::binary) << content;
    return File(name);
  }

  // Runs build/bin/orchard with `args`, each single-quoted for the shell (none holds a quote).
  ProgramRun Orchard(const std::vector<std::string>& args) const {
    std::string command = ORCHARD_CLI_PATH;
    for (const std::string& a : args) command += " '" + a + "'";
    command += " >" + File("stdout") + " 2>" + File("stderr");
    const int status = std::system(command.c_str());
    ProgramRun r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = ReadFile(File("stdout"));
    r.err = ReadFile(File("stderr"));
    return r;
  }

  json EvalJson(std::vector<std::string> extra = {}) const {
    std::vector<std::string> args = {"eval", "--truth", kTruth, "--export", kExport, "--json"};
    args.insert(args.end(), extra.begin(), extra.end());
    const ProgramRun r = Orchard(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.err, "");
    return json::parse(r.out);
  }

  // The command failed with one "orchard: error: ... (CODE)" line naming `what`.
  void ExpectError(const ProgramRun& r, const std::string& code, const std::string& what) const {
    EXPECT_NE(r.exit_code, 0);
    EXPECT_THAT(r.err, StartsWith("orchard: error: "));
    EXPECT_THAT(r.err, HasSubstr("(" + code + ")\n"));
    EXPECT_THAT(r.err, HasSubstr(what));
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "");
  }

  orchard::testing::TempDir dir_;
};

TEST_F(EvalCliTest, HandMadeCaseGivesTheHandNumbers) {
  const json r = EvalJson();
  // Counts: S1 6 estimates vs 5 observable (F4 is not), S2 6 vs 6.
  EXPECT_EQ(r["count"]["estimated"], 12);
  EXPECT_EQ(r["count"]["truth_observable"], 11);
  EXPECT_EQ(r["count"]["error"], 1);
  EXPECT_NEAR(r["count"]["abs_error_percent"].get<double>(), 100.0 / 11.0, 1e-9);
  const json& s1 = r["sessions"][0];
  const json& s2 = r["sessions"][1];
  EXPECT_EQ(s1["session"], "S1");
  EXPECT_EQ(s1["date"], "2024-06-12");
  EXPECT_EQ(s1["count"]["error"], 1);
  EXPECT_NEAR(s1["count"]["abs_error_percent"].get<double>(), 20.0, 1e-9);
  EXPECT_EQ(s2["count"]["error"], 0);
  // Batches of 3: T1-T3 and T4. S1: 4 vs 4 (F1, F2, F3, F5 against e1-e4), T4: 2 (e5 by
  // position, e6) vs 1. S2: 4 vs 4, 2 vs 2. Errors 0, 1, 0, 0.
  ASSERT_EQ(s1["batches"].size(), 2u);
  EXPECT_EQ(s1["batches"][0]["trees"], json({"T1", "T2", "T3"}));
  EXPECT_EQ(s1["batches"][1]["estimated"], 2);
  EXPECT_EQ(s1["batches"][1]["truth_observable"], 1);
  EXPECT_EQ(s1["trees_from_position"], 1);
  EXPECT_DOUBLE_EQ(s1["batch_stats"]["mean_abs_error"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(s1["batch_stats"]["std_abs_error"].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(r["batch_stats"]["mean_abs_error"].get<double>(), 0.25);
  EXPECT_NEAR(r["batch_stats"]["std_abs_error"].get<double>(), std::sqrt(0.1875), 1e-12);
  EXPECT_DOUBLE_EQ(r["batch_stats"]["mean_truth_observable"].get<double>(), 2.75);
  EXPECT_NEAR(r["batch_stats"]["mean_abs_error_percent"].get<double>(), 100.0 / 11.0, 1e-9);
  // Matching: S1 e1-e5 (e4 to the non-observable F4), e6 unmatched, F5 missed; S2 all six.
  EXPECT_EQ(s1["matching"]["matched"], 5);
  EXPECT_EQ(s1["matching"]["matched_observable"], 4);
  EXPECT_EQ(s1["matching"]["unmatched_estimated"], 1);
  EXPECT_EQ(s1["matching"]["unmatched_truth_observable"], 1);
  EXPECT_EQ(s1["matching"]["alignment"]["refined"], false);  // 5 pairs: too few to fit
  EXPECT_EQ(s2["matching"]["matched"], 6);
  // Size, cm: S1 |5.2-5.0|, |4.9-5.2|, 0, |5.0-5.5| (e4 has none); S2 0 x5 and |6.6-6.5|.
  EXPECT_EQ(s1["size_abs_error_cm"]["count"], 4);
  EXPECT_EQ(s1["matched_without_diameter"], 1);
  EXPECT_NEAR(s1["size_abs_error_cm"]["mean"].get<double>(), 0.25, 1e-9);
  EXPECT_NEAR(s1["size_abs_error_cm"]["std"].get<double>(), std::sqrt(0.0325), 1e-9);
  EXPECT_EQ(r["size_abs_error_cm"]["count"], 10);
  EXPECT_NEAR(r["size_abs_error_cm"]["mean"].get<double>(), 0.11, 1e-9);
  // Position, m: S1 0.02, 0, 0.03, 0, 0.04; S2 all 0.
  EXPECT_NEAR(s1["position_error_m"]["median"].get<double>(), 0.02, 1e-9);
  EXPECT_NEAR(s1["position_error_m"]["mean"].get<double>(), 0.018, 1e-9);
  EXPECT_NEAR(r["position_error_m"]["median"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(r["position_error_m"]["mean"].get<double>(), 0.09 / 11.0, 1e-9);
  // Association S1 -> S2: links I1 (F1-F1, right), I2 (F2-F3), I3 (F3-F2), I6 (nothing-F7):
  // TP 1, FP 3. True links F1, F2, F3, F6: F2, F3 wrongly linked, F6 not linked: FN 3.
  ASSERT_EQ(r["association"]["pairs"].size(), 1u);
  const json& pair = r["association"]["pairs"][0];
  EXPECT_EQ(pair["from"], "S1");
  EXPECT_EQ(pair["to"], "S2");
  EXPECT_EQ(pair["predicted_links"], 4);
  EXPECT_EQ(pair["true_links"], 4);
  EXPECT_EQ(pair["tp"], 1);
  EXPECT_EQ(pair["fp"], 3);
  EXPECT_EQ(pair["fn"], 3);
  EXPECT_DOUBLE_EQ(pair["precision"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(pair["recall"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(pair["f1"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(r["association"]["mean_f1"].get<double>(), 0.25);
  EXPECT_EQ(r["notes"], json::array());
  EXPECT_DOUBLE_EQ(r["options"]["gate_m"].get<double>(), 0.10);
  EXPECT_EQ(r["options"]["batch_size"], 3);
}

TEST_F(EvalCliTest, GateAndBatchSizeFlags) {
  // A 3.5 cm gate drops e5 (4 cm from F6): F6 is no longer a true link. Links still 4 with
  // TP 1; true links F1, F2, F3 with FN 2 (F2, F3).
  const json gated = EvalJson({"--gate-m", "0.035"});
  EXPECT_EQ(gated["sessions"][0]["matching"]["matched"], 4);
  const json& pair = gated["association"]["pairs"][0];
  EXPECT_EQ(pair["true_links"], 3);
  EXPECT_EQ(pair["fn"], 2);
  EXPECT_DOUBLE_EQ(pair["recall"].get<double>(), 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(pair["f1"].get<double>(), 2.0 / 7.0);
  EXPECT_DOUBLE_EQ(gated["options"]["gate_m"].get<double>(), 0.035);

  // Batches of 2: T1-T2 and T3-T4. S1: 4 vs 3, 2 vs 2; S2: 3 vs 3, 3 vs 3.
  const json two = EvalJson({"--batch-size", "2"});
  const json& b = two["sessions"][0]["batches"];
  ASSERT_EQ(b.size(), 2u);
  EXPECT_EQ(b[0]["trees"], json({"T1", "T2"}));
  EXPECT_EQ(b[0]["error"], 1);
  EXPECT_EQ(b[1]["error"], 0);
  EXPECT_DOUBLE_EQ(two["batch_stats"]["mean_abs_error"].get<double>(), 0.25);
  EXPECT_DOUBLE_EQ(two["batch_stats"]["mean_truth_observable"].get<double>(), 2.75);
}

TEST_F(EvalCliTest, TableByDefault) {
  const ProgramRun r = Orchard({"eval", "--truth", kTruth, "--export", kExport});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("Counts (against observable fruits; batches of 3 trees)"));
  EXPECT_THAT(r.out, HasSubstr("S1       2024-06-12  6          5           1      20.0"));
  EXPECT_THAT(r.out, HasSubstr("4D association"));
  EXPECT_THAT(r.out, HasSubstr("0.250      0.250   0.250"));
}

TEST_F(EvalCliTest, UnreadableAndInvalidFilesAreOneLineErrors) {
  const std::string missing = File("nope.json");
  ExpectError(Orchard({"eval", "--truth", missing, "--export", kExport}), "NOT_FOUND", missing);

  const std::string garbage = Write("garbage.json", "{\"sessions\": [");
  ExpectError(Orchard({"eval", "--truth", kTruth, "--export", garbage}), "INVALID_ARGUMENT",
              garbage + ": not valid JSON");

  json bad_export = json::parse(ReadFile(kExport));
  bad_export["sessions"][0]["fruits"][1]["position"] = json::array({1.0, 2.0});
  const std::string short_position = Write("short.json", bad_export.dump());
  ExpectError(Orchard({"eval", "--truth", kTruth, "--export", short_position}), "INVALID_ARGUMENT",
              short_position + ": sessions[0].fruits[1].position: expected an array of 3 numbers");

  json bad_truth = json::parse(ReadFile(kTruth));
  bad_truth["sessions"][1].erase("world_from_odom");
  const std::string no_frame = Write("no_frame.json", bad_truth.dump());
  ExpectError(Orchard({"eval", "--truth", no_frame, "--export", kExport}), "INVALID_ARGUMENT",
              no_frame + ": sessions[1].world_from_odom: missing");

  bad_truth = json::parse(ReadFile(kTruth));
  bad_truth["sessions"][0]["world_from_odom"][0][0] = 2.0;
  const std::string not_rigid = Write("not_rigid.json", bad_truth.dump());
  ExpectError(Orchard({"eval", "--truth", not_rigid, "--export", kExport}), "INVALID_ARGUMENT",
              "sessions[0].world_from_odom: not a rigid transform");

  bad_truth = json::parse(ReadFile(kTruth));
  bad_truth["sessions"][0]["fruits"][2]["observable"] = "yes";
  const std::string bad_flag = Write("bad_flag.json", bad_truth.dump());
  ExpectError(Orchard({"eval", "--truth", bad_flag, "--export", kExport}), "INVALID_ARGUMENT",
              "sessions[0].fruits[2].observable: expected true or false");

  bad_export = json::parse(ReadFile(kExport));
  bad_export["sessions"][1]["date"] = "2024-12-24";
  const std::string other_date = Write("other_date.json", bad_export.dump());
  ExpectError(Orchard({"eval", "--truth", kTruth, "--export", other_date}), "INVALID_ARGUMENT",
              "export session S2 (2024-12-24) has no ground-truth session of that date");

  bad_export = json::parse(ReadFile(kExport));
  bad_export["identities"][1]["members"][0]["fruit"] = "e9";
  const std::string bad_member = Write("bad_member.json", bad_export.dump());
  ExpectError(Orchard({"eval", "--truth", kTruth, "--export", bad_member}), "INVALID_ARGUMENT",
              "identity I2: member fruit e9 is not in session S1");
}

TEST_F(EvalCliTest, UsageErrorsExitTwo) {
  const ProgramRun no_export = Orchard({"eval", "--truth", kTruth});
  EXPECT_EQ(no_export.exit_code, 2);
  EXPECT_THAT(no_export.err, HasSubstr("--export"));
  const ProgramRun zero_batch =
      Orchard({"eval", "--truth", kTruth, "--export", kExport, "--batch-size", "0"});
  EXPECT_EQ(zero_batch.exit_code, 2);
  const ProgramRun small_alignment_gate =
      Orchard({"eval", "--truth", kTruth, "--export", kExport, "--alignment-gate-m", "0.05"});
  EXPECT_EQ(small_alignment_gate.exit_code, 2);
  EXPECT_THAT(small_alignment_gate.err, HasSubstr("alignment_gate_m"));
}

}  // namespace
}  // namespace orchard::integration
