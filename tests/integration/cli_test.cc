// The `orchard` CLI: exit codes, one-line errors, --json documents, token lookup.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <regex>

#include "client/cli/sha256_file.h"
#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::StartsWith;

// stderr is exactly one "orchard: error: ... (CODE)" line.
void ExpectOneLineError(const CliResult& r, const std::string& code) {
  EXPECT_THAT(r.err, StartsWith("orchard: error: ")) << Describe(r);
  EXPECT_THAT(r.err, HasSubstr("(" + code + ")\n")) << Describe(r);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << Describe(r);
}

TEST(Sha256FileTest, MatchesKnownVectors) {
  TempDir dir;
  std::ofstream(dir.File("abc")) << "abc";
  EXPECT_EQ(*cli::Sha256File(dir.File("abc")),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  std::ofstream(dir.File("empty")).close();
  EXPECT_EQ(*cli::Sha256File(dir.File("empty")),
            "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  // Larger than one read block, not a multiple of it.
  WriteGarbageFile(dir.File("noise"), (3 << 20) + 17, 7);
  std::ifstream in(dir.File("noise"), std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(*cli::Sha256File(dir.File("noise")), cli::Sha256Hex(bytes));
  EXPECT_FALSE(cli::Sha256File(dir.File("missing")).ok());
}

TEST(CliLocalTest, UsageErrorsExitTwo) {
  const CliResult none = RunCli({});
  EXPECT_EQ(none.exit_code, 2);
  ExpectOneLineError(none, "INVALID_ARGUMENT");

  const CliResult no_orchard = RunCli({"upload", "/etc/hostname", "--date", "2024-06-12"});
  EXPECT_EQ(no_orchard.exit_code, 2);
  EXPECT_THAT(no_orchard.err, HasSubstr("--orchard"));

  const CliResult bad_date =
      RunCli({"upload", "/etc/hostname", "--orchard", "o", "--date", "2024-02-30"});
  EXPECT_EQ(bad_date.exit_code, 2);
  ExpectOneLineError(bad_date, "INVALID_ARGUMENT");

  const CliResult no_file =
      RunCli({"upload", "/nonexistent.bag", "--orchard", "o", "--date", "2024-06-12"});
  EXPECT_EQ(no_file.exit_code, 2);

  const CliResult bad_role = RunCli({"tokens", "create", "--role", "root"});
  EXPECT_EQ(bad_role.exit_code, 2);

  const CliResult help = RunCli({"--help"});
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_THAT(help.out, HasSubstr("upload"));
}

TEST(CliLocalTest, UnreachableServerIsNamed) {
  const std::string address = "127.0.0.1:" + std::to_string(UnusedPort());
  const CliResult r =
      RunCli({"--server", address, "--token", "t", "--timeout", "5", "jobs", "list"});
  EXPECT_EQ(r.exit_code, 1);
  ExpectOneLineError(r, "UNAVAILABLE");
  EXPECT_THAT(r.err, HasSubstr(address));
  // ORCHARD_SERVER is the default address.
  const CliResult env = RunCli({"orchards", "list"}, {{"ORCHARD_SERVER", address}});
  EXPECT_EQ(env.exit_code, 1);
  EXPECT_THAT(env.err, HasSubstr(address));
}

TEST(CliLocalTest, InspectReportsUsableAndUnusableBags) {
  TempDir dir;
  WriteTestBag(dir.File("good.bag"));
  WriteGarbageFile(dir.File("bad.bag"), 4096, 3);

  const CliResult good = RunCli({"inspect", dir.File("good.bag")});
  EXPECT_EQ(good.exit_code, 0) << Describe(good);
  for (const char* topic : {"/ouster/points", "/spinnaker/image_raw", "/Odometry"}) {
    EXPECT_THAT(good.out, HasSubstr(topic));
  }
  const CliResult as_json = RunCli({"--json", "inspect", dir.File("good.bag")});
  ASSERT_EQ(as_json.exit_code, 0) << Describe(as_json);
  const json report = json::parse(as_json.out);
  ASSERT_EQ(report["bags"].size(), 1u);

  const CliResult bad = RunCli({"inspect", dir.File("bad.bag")});
  EXPECT_NE(bad.exit_code, 0) << Describe(bad);
  EXPECT_THAT(bad.err, HasSubstr("bad.bag"));
}

class CliTest : public ServerTest {};

TEST_F(CliTest, UploadWaitJsonAndQueries) {
  const std::string bag = MakeBag("session.bag");
  const CliResult up = RunCliAgainst(*server_, {"--json", "upload", bag, "--orchard", "north",
                                                "--date", "2024-06-12", "--row", "R1", "--wait"});
  ASSERT_EQ(up.exit_code, 0) << Describe(up);
  const json u = json::parse(up.out);
  ASSERT_TRUE(u["session"].is_string());
  ASSERT_TRUE(u["job"].is_string());
  EXPECT_EQ(u["state"], "succeeded");
  const std::string session = u["session"], job = u["job"];

  const CliResult show = RunCliAgainst(*server_, {"--json", "jobs", "show", job});
  ASSERT_EQ(show.exit_code, 0) << Describe(show);
  const json j = json::parse(show.out);
  EXPECT_EQ(j["id"], job);
  EXPECT_EQ(j["state"], "succeeded");
  EXPECT_EQ(j["kind"], "localize");
  EXPECT_EQ(j["session"], session);

  const CliResult list = RunCliAgainst(*server_, {"jobs", "list", "--json"});
  ASSERT_EQ(list.exit_code, 0) << Describe(list);
  bool listed = false;
  const json listed_jobs = json::parse(list.out);
  for (const auto& item : listed_jobs["jobs"]) listed |= item["id"] == job;
  EXPECT_TRUE(listed) << list.out;

  const CliResult sessions =
      RunCliAgainst(*server_, {"--json", "sessions", "list", "--orchard", "north"});
  ASSERT_EQ(sessions.exit_code, 0) << Describe(sessions);
  const json s = json::parse(sessions.out)["sessions"];
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0]["id"], session);
  EXPECT_EQ(s[0]["date"], "2024-06-12");
  EXPECT_EQ(s[0]["row"], "R1");
  EXPECT_EQ(s[0]["state"], "done");

  const CliResult orchards = RunCliAgainst(*server_, {"--json", "orchards", "list"});
  ASSERT_EQ(orchards.exit_code, 0) << Describe(orchards);
  bool has_north = false;
  const json listed_orchards = json::parse(orchards.out);
  for (const auto& o : listed_orchards["orchards"]) has_north |= o["name"] == "north";
  EXPECT_TRUE(has_north) << orchards.out;

  for (const char* by : {"session", "row", "tree"}) {
    const CliResult counts =
        RunCliAgainst(*server_, {"--json", "counts", "--orchard", "north", "--by", by});
    ASSERT_EQ(counts.exit_code, 0) << Describe(counts);
    const json c = json::parse(counts.out);
    EXPECT_EQ(c["group_by"], by);
    ASSERT_TRUE(c["total"].is_number_integer());
    int64_t sum = 0;
    for (const auto& row : c["rows"]) sum += row["count"].get<int64_t>();
    EXPECT_EQ(sum, c["total"].get<int64_t>());
  }

  const CliResult human = RunCliAgainst(*server_, {"sessions", "list", "--orchard", "north"});
  ASSERT_EQ(human.exit_code, 0) << Describe(human);
  EXPECT_THAT(human.out, HasSubstr(session));
  EXPECT_THAT(human.out, HasSubstr("2024-06-12"));
}

TEST_F(CliTest, ExportJsonFollowsTheInterfaceSchema) {
  const CliResult up = RunCliAgainst(*server_, {"--json", "upload", MakeBag("e.bag"), "--orchard",
                                                "exp", "--date", "2024-06-12", "--wait"});
  ASSERT_EQ(up.exit_code, 0) << Describe(up);
  const json u = json::parse(up.out);

  const std::string out = ScratchFile("export.json");
  const CliResult r = RunCliAgainst(
      *server_, {"--json", "export", "--orchard", "exp", "--format", "json", "--out", out});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_EQ(json::parse(r.out)["out"], out);
  std::ifstream in(out);
  const json e = json::parse(in);
  EXPECT_EQ(e["orchard"], "exp");
  ASSERT_TRUE(e["sessions"].is_array());
  ASSERT_EQ(e["sessions"].size(), 1u);
  const json& s = e["sessions"][0];
  EXPECT_EQ(s["id"], u["session"]);
  EXPECT_EQ(s["date"], "2024-06-12");
  EXPECT_EQ(s["state"], "done");
  ASSERT_TRUE(s["fruits"].is_array());
  for (const json& f : s["fruits"]) {
    for (const char* key :
         {"id", "position", "diameter_m", "diameter_sigma_m", "tree", "observations", "identity"}) {
      EXPECT_TRUE(f.contains(key)) << key;
    }
    EXPECT_EQ(f["position"].size(), 3u);
  }
  ASSERT_TRUE(e["identities"].is_array());

  const std::string csv = ScratchFile("export.csv");
  const CliResult c =
      RunCliAgainst(*server_, {"export", "--orchard", "exp", "--format", "csv", "--out", csv});
  ASSERT_EQ(c.exit_code, 0) << Describe(c);
  std::ifstream csv_in(csv);
  std::string header;
  std::getline(csv_in, header);
  EXPECT_THAT(header, StartsWith("orchard,session,date,fruit,x,y,z,diameter_m"));
}

TEST_F(CliTest, FailedJobExitsNonZeroWithItsError) {
  const std::string garbage = ScratchFile("garbage.bag");
  WriteGarbageFile(garbage, 200000, 31);
  const CliResult r = RunCliAgainst(*server_, {"--json", "upload", garbage, "--orchard", "bad",
                                               "--date", "2024-06-12", "--wait"});
  EXPECT_EQ(r.exit_code, 1) << Describe(r);
  const json j = json::parse(r.out);
  EXPECT_EQ(j["state"], "failed");
  EXPECT_FALSE(j["error"].get<std::string>().empty());
  EXPECT_TRUE(
      std::regex_search(r.err, std::regex("orchard: error: job \\S+ failed: .+ \\([A-Z_]+\\)\n")))
      << r.err;

  const CliResult show = RunCliAgainst(*server_, {"jobs", "show", j["job"]});
  EXPECT_EQ(show.exit_code, 0) << Describe(show);
  EXPECT_THAT(show.out, HasSubstr("state:      failed"));
}

TEST_F(CliTest, AuthFailuresAreOneLineErrors) {
  const CliResult wrong = RunCliAgainst(*server_, {"orchards", "list"}, "wrong-token");
  EXPECT_EQ(wrong.exit_code, 1);
  ExpectOneLineError(wrong, "UNAUTHENTICATED");

  const CliResult none = RunCli({"--server", server_->grpc_address(), "orchards", "list"});
  EXPECT_EQ(none.exit_code, 1);
  ExpectOneLineError(none, "UNAUTHENTICATED");
  EXPECT_THAT(none.err, HasSubstr("no token"));

  const CliResult missing = RunCliAgainst(*server_, {"jobs", "show", "999999"});
  EXPECT_EQ(missing.exit_code, 1);
  ExpectOneLineError(missing, "NOT_FOUND");
}

TEST_F(CliTest, ScopedUploaderUploadsOnlyIntoItsOrchard) {
  ASSERT_TRUE(api_->CreateOrchard("mine").ok());
  ASSERT_TRUE(api_->CreateOrchard("theirs").ok());
  v1::CreateTokenResponse token;
  ASSERT_TRUE(api_->CreateToken(v1::ROLE_UPLOADER, "mine", "field laptop", &token).ok());
  const std::string bag = MakeBag("scoped.bag");

  const CliResult ok = RunCliAgainst(
      *server_, {"--json", "upload", bag, "--orchard", "mine", "--date", "2024-06-12", "--wait"},
      token.secret());
  ASSERT_EQ(ok.exit_code, 0) << Describe(ok);
  EXPECT_EQ(json::parse(ok.out)["state"], "succeeded");

  const CliResult denied = RunCliAgainst(
      *server_, {"upload", bag, "--orchard", "theirs", "--date", "2024-06-12"}, token.secret());
  EXPECT_EQ(denied.exit_code, 1);
  // Progress lines may come first; the error is the last line.
  EXPECT_TRUE(std::regex_search(
      denied.err, std::regex("(^|\n)orchard: error: [^\n]+ \\(PERMISSION_DENIED\\)\n$")))
      << denied.err;
  std::vector<v1::Session> sessions;
  ASSERT_TRUE(api_->ListSessions("theirs", &sessions).ok());
  EXPECT_TRUE(sessions.empty());
}

TEST_F(CliTest, TokenLookupOrder) {
  const std::string& server = server_->grpc_address();
  const std::string admin = server_->admin_token();
  // ORCHARD_TOKEN.
  EXPECT_EQ(RunCli({"--server", server, "orchards", "list"}, {{"ORCHARD_TOKEN", admin}}).exit_code,
            0);
  // --token beats ORCHARD_TOKEN.
  EXPECT_EQ(RunCli({"--server", server, "--token", admin, "orchards", "list"},
                   {{"ORCHARD_TOKEN", "wrong"}})
                .exit_code,
            0);
  EXPECT_EQ(RunCli({"--server", server, "--token", "wrong", "orchards", "list"},
                   {{"ORCHARD_TOKEN", admin}})
                .exit_code,
            1);
  // ~/.config/orchard/token, under a HOME of our own.
  TempDir home;
  std::filesystem::create_directories(home.File(".config/orchard"));
  std::ofstream(home.File(".config/orchard/token")) << admin << "\n";
  EXPECT_EQ(RunCli({"--server", server, "orchards", "list"}, {{"HOME", home.path()}}).exit_code, 0);
  EXPECT_EQ(RunCli({"--server", server, "orchards", "list"},
                   {{"HOME", home.path()}, {"ORCHARD_TOKEN", "wrong"}})
                .exit_code,
            1);
}

TEST_F(CliTest, TokensCreateListDelete) {
  const CliResult created = RunCliAgainst(
      *server_,
      {"--json", "tokens", "create", "--role", "viewer", "--orchard", "north", "--name", "dash"});
  ASSERT_EQ(created.exit_code, 0) << Describe(created);
  const json t = json::parse(created.out);
  EXPECT_EQ(t["role"], "viewer");
  EXPECT_EQ(t["orchard"], "north");
  EXPECT_EQ(t["name"], "dash");
  const std::string secret = t["secret"], id = t["id"];
  ASSERT_FALSE(secret.empty());

  const CliResult listed = RunCliAgainst(*server_, {"--json", "tokens", "list"});
  ASSERT_EQ(listed.exit_code, 0) << Describe(listed);
  EXPECT_THAT(listed.out, HasSubstr("\"dash\""));
  EXPECT_THAT(listed.out, ::testing::Not(HasSubstr(secret)));

  // The viewer may read but not manage tokens.
  EXPECT_EQ(RunCliAgainst(*server_, {"orchards", "list"}, secret).exit_code, 0);
  const CliResult denied = RunCliAgainst(*server_, {"tokens", "list"}, secret);
  EXPECT_EQ(denied.exit_code, 1);
  ExpectOneLineError(denied, "PERMISSION_DENIED");

  ASSERT_EQ(RunCliAgainst(*server_, {"tokens", "delete", id}).exit_code, 0);
  const CliResult revoked = RunCliAgainst(*server_, {"orchards", "list"}, secret);
  EXPECT_EQ(revoked.exit_code, 1);
  ExpectOneLineError(revoked, "UNAUTHENTICATED");
}

}  // namespace
}  // namespace orchard::integration

namespace orchard::integration {
namespace {

TEST(CliLocalTest, SegmentErrorsAreOneLine) {
  TempDir dir;
  std::ofstream(dir.File("not_an_image.png")) << "text, not a PNG";
  const CliResult missing = RunCli({"segment", dir.File("missing.png")});
  EXPECT_EQ(missing.exit_code, 1);
  ExpectOneLineError(missing, "NOT_FOUND");
  const CliResult garbage = RunCli({"segment", dir.File("not_an_image.png")});
  EXPECT_EQ(garbage.exit_code, 1);
  ExpectOneLineError(garbage, "INVALID_ARGUMENT");
  const CliResult backend = RunCli({"segment", "--backend", "yolo", dir.File("x.png")});
  EXPECT_EQ(backend.exit_code, 2);
  ExpectOneLineError(backend, "INVALID_ARGUMENT");
  const CliResult model =
      RunCli({"segment", "--backend", "onnx", "--model", dir.File("none.onnx"), dir.File("x.png")});
  EXPECT_EQ(model.exit_code, 1);
  ExpectOneLineError(model, "NOT_FOUND");
}

}  // namespace
}  // namespace orchard::integration
