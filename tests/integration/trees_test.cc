// Tree layouts end to end (`orchard trees import|list`, ImportTrees/ListTrees
// over gRPC and REST) and per-job parameters (`orchard upload --param`).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <httplib.h>

#include <algorithm>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

using nlohmann::json;
using ::testing::HasSubstr;

class TreesTest : public ServerTest {
 protected:
  std::string WriteFile(const std::string& name, const std::string& text) {
    const std::string path = ScratchFile(name);
    std::ofstream(path) << text;
    return path;
  }

  std::string CreateToken(v1::Role role, const std::string& orchard) {
    v1::CreateTokenResponse created;
    const grpc::Status s = api_->CreateToken(role, orchard, "t", &created);
    EXPECT_TRUE(s.ok()) << StatusText(s);
    return created.secret();
  }

  grpc::Status ListTrees(ApiClient& client, const std::string& orchard,
                         v1::ListTreesResponse* out) {
    v1::ListTreesRequest request;
    request.set_orchard(orchard);
    return client.orchards().ListTrees(client.Context().get(), request, out);
  }

  httplib::Result RestPost(const std::string& path, const std::string& body,
                           const std::string& token) const {
    httplib::Client client(server_->http_host(), server_->http_port());
    client.set_read_timeout(30, 0);
    httplib::Headers headers;
    if (!token.empty()) headers.emplace("Authorization", "Bearer " + token);
    return client.Post(path.c_str(), headers, body, "application/json");
  }
};

TEST_F(TreesTest, CliImportThenListOverGrpcRestAndCli) {
  const std::string csv = WriteFile("trees.csv",
                                    "tree_id,row,x,y,z\n"
                                    "T01,R1,1.5,0.25,0.1\n"
                                    "T02,R1,3.0,0.5,\n"
                                    "T03,R2,4.5,-2.0,0.3\n");
  // The orchard does not exist yet: import creates it.
  const CliResult imported =
      RunCliAgainst(*server_, {"--json", "trees", "import", "--orchard", "grove", csv});
  ASSERT_EQ(imported.exit_code, 0) << Describe(imported);
  const json summary = json::parse(imported.out);
  EXPECT_EQ(summary["orchard"], "grove");
  EXPECT_EQ(summary["imported"], 3);
  EXPECT_EQ(summary["tree_count"], 3);

  v1::ListTreesResponse listed;
  ASSERT_TRUE(ListTrees(*api_, "grove", &listed).ok());
  ASSERT_EQ(listed.trees_size(), 3);
  EXPECT_EQ(listed.trees(0).id(), "T01");
  EXPECT_EQ(listed.trees(0).row(), "R1");
  EXPECT_THAT(listed.trees(0).position(), ::testing::ElementsAre(1.5, 0.25, 0.1));
  EXPECT_THAT(listed.trees(1).position(), ::testing::ElementsAre(3.0, 0.5));
  EXPECT_EQ(listed.trees(2).row(), "R2");
  EXPECT_EQ(listed.trees(2).source(), "imported");
  EXPECT_FALSE(listed.trees(2).has_latlon());

  v1::GetOrchardRequest get;
  get.set_name("grove");
  v1::GetOrchardResponse orchard;
  ASSERT_TRUE(api_->orchards().GetOrchard(api_->Context().get(), get, &orchard).ok());
  EXPECT_EQ(orchard.orchard().tree_count(), 3);

  const httplib::Result rest = RestGet("/v1/orchards/grove/trees", server_->admin_token());
  ASSERT_TRUE(rest);
  ASSERT_EQ(rest->status, 200) << rest->body;
  const json body = json::parse(rest->body);
  ASSERT_EQ(body["trees"].size(), 3u);
  EXPECT_EQ(body["trees"][2]["id"], "T03");
  EXPECT_EQ(body["trees"][2]["position"], json::array({4.5, -2.0, 0.3}));

  const CliResult table = RunCliAgainst(*server_, {"trees", "list", "--orchard", "grove"});
  ASSERT_EQ(table.exit_code, 0) << Describe(table);
  EXPECT_THAT(table.out, HasSubstr("SOURCE"));
  EXPECT_THAT(table.out, HasSubstr("T03"));
  const CliResult as_json =
      RunCliAgainst(*server_, {"--json", "trees", "list", "--orchard", "grove"});
  ASSERT_EQ(as_json.exit_code, 0) << Describe(as_json);
  EXPECT_EQ(json::parse(as_json.out)["trees"][0]["position"], json::array({1.5, 0.25, 0.1}));
}

TEST_F(TreesTest, ListTreesPagesOverGrpcRestAndCli) {
  // More trees than the server's default page (100): the CLI follows the pages.
  std::string csv = "tree_id,row,x,y\n";
  for (int i = 1; i <= 250; ++i) csv += absl::StrCat("T", i, ",R", 1 + i / 100, ",", i, ",0\n");
  ASSERT_EQ(
      RunCliAgainst(*server_, {"trees", "import", "--orchard", "big", WriteFile("big.csv", csv)})
          .exit_code,
      0);
  ASSERT_EQ(RunCliAgainst(*server_, {"trees", "import", "--orchard", "small",
                                     WriteFile("small.csv", "T1,R1,1,1\nT2,R1,2,2\n")})
                .exit_code,
            0);

  v1::ListTreesResponse first;
  ASSERT_TRUE(ListTrees(*api_, "big", &first).ok());
  EXPECT_EQ(first.trees_size(), 100);
  EXPECT_FALSE(first.next_page_token().empty());

  std::vector<std::string> ids;
  v1::ListTreesRequest request;
  request.set_orchard("big");
  request.set_page_size(64);
  int pages = 0;
  do {
    v1::ListTreesResponse page;
    const grpc::Status s = api_->orchards().ListTrees(api_->Context().get(), request, &page);
    ASSERT_TRUE(s.ok()) << StatusText(s);
    EXPECT_LE(page.trees_size(), 64);
    for (const v1::Tree& t : page.trees()) ids.push_back(t.id());
    request.set_page_token(page.next_page_token());
    ++pages;
  } while (!request.page_token().empty());
  EXPECT_EQ(pages, 4);
  ASSERT_EQ(ids.size(), 250u);
  for (int i = 0; i < 250; ++i) EXPECT_EQ(ids[i], absl::StrCat("T", i + 1));

  // A token is bound to its orchard; a negative size is refused.
  request.set_orchard("small");
  request.set_page_token(first.next_page_token());
  v1::ListTreesResponse refused;
  EXPECT_EQ(api_->orchards().ListTrees(api_->Context().get(), request, &refused).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  request.set_page_token("");
  request.set_page_size(-1);
  EXPECT_EQ(api_->orchards().ListTrees(api_->Context().get(), request, &refused).error_code(),
            grpc::StatusCode::INVALID_ARGUMENT);
  request.set_page_size(0);
  ASSERT_TRUE(api_->orchards().ListTrees(api_->Context().get(), request, &refused).ok());
  EXPECT_EQ(refused.trees_size(), 2);
  EXPECT_TRUE(refused.next_page_token().empty());

  const httplib::Result rest =
      RestGet("/v1/orchards/big/trees?page_size=200", server_->admin_token());
  ASSERT_TRUE(rest);
  ASSERT_EQ(rest->status, 200) << rest->body;
  const json page1 = json::parse(rest->body);
  ASSERT_EQ(page1["trees"].size(), 200u);
  const httplib::Result rest2 = RestGet("/v1/orchards/big/trees?page_size=200&page_token=" +
                                            page1["next_page_token"].get<std::string>(),
                                        server_->admin_token());
  ASSERT_TRUE(rest2);
  ASSERT_EQ(rest2->status, 200) << rest2->body;
  const json page2 = json::parse(rest2->body);
  ASSERT_EQ(page2["trees"].size(), 50u);
  EXPECT_EQ(page2["trees"][0]["id"], "T201");
  EXPECT_FALSE(page2.contains("next_page_token") &&
               !page2["next_page_token"].get<std::string>().empty());
  const httplib::Result bad =
      RestGet("/v1/orchards/small/trees?page_token=" + page1["next_page_token"].get<std::string>(),
              server_->admin_token());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400) << bad->body;

  const CliResult all = RunCliAgainst(*server_, {"--json", "trees", "list", "--orchard", "big"});
  ASSERT_EQ(all.exit_code, 0) << Describe(all);
  const json listed = json::parse(all.out)["trees"];
  ASSERT_EQ(listed.size(), 250u);
  EXPECT_EQ(listed[249]["id"], "T250");
}

TEST_F(TreesTest, ReimportReplacesAndMergeKeeps) {
  const std::string first = WriteFile("a.csv", "T1,R1,1,1\nT2,R1,2,2\nT3,R1,3,3\n");
  ASSERT_EQ(RunCliAgainst(*server_, {"trees", "import", "--orchard", "o", first}).exit_code, 0);
  const std::string second = WriteFile("b.csv", "T2,R1,20,20\nT4,R2,4,4\n");
  const CliResult again = RunCliAgainst(*server_, {"trees", "import", "--orchard", "o", second});
  ASSERT_EQ(again.exit_code, 0) << Describe(again);
  EXPECT_THAT(again.out, HasSubstr("it has 2 trees"));

  v1::ListTreesResponse listed;
  ASSERT_TRUE(ListTrees(*api_, "o", &listed).ok());
  std::map<std::string, v1::Tree> by_id;
  for (const v1::Tree& t : listed.trees()) by_id[t.id()] = t;
  ASSERT_EQ(by_id.size(), 2u);
  EXPECT_EQ(by_id.count("T1"), 0u);
  EXPECT_EQ(by_id["T2"].position(0), 20.0);
  EXPECT_EQ(by_id["T4"].row(), "R2");

  const std::string more = WriteFile("c.csv", "T9,R3,9,9\n");
  ASSERT_EQ(
      RunCliAgainst(*server_, {"trees", "import", "--merge", "--orchard", "o", more}).exit_code, 0);
  ASSERT_TRUE(ListTrees(*api_, "o", &listed).ok());
  EXPECT_EQ(listed.trees_size(), 3);
}

TEST_F(TreesTest, LatLonLayouts) {
  const std::string flagged = WriteFile("ll.csv", "T1,R1,46.0712,11.1224\n");
  ASSERT_EQ(RunCliAgainst(*server_, {"trees", "import", "--latlon", "--orchard", "geo", flagged})
                .exit_code,
            0);
  v1::ListTreesResponse listed;
  ASSERT_TRUE(ListTrees(*api_, "geo", &listed).ok());
  ASSERT_EQ(listed.trees_size(), 1);
  EXPECT_TRUE(listed.trees(0).has_latlon());
  EXPECT_DOUBLE_EQ(listed.trees(0).lat(), 46.0712);
  EXPECT_DOUBLE_EQ(listed.trees(0).lon(), 11.1224);
  EXPECT_EQ(listed.trees(0).position_size(), 0);
}

TEST_F(TreesTest, BadCsvFailsWithTheLineNumber) {
  const std::string bad = WriteFile("bad.csv", "tree_id,row,x,y\nT1,R1,1,2\nT2,R1,1,north\n");
  const CliResult r = RunCliAgainst(*server_, {"trees", "import", "--orchard", "o", bad});
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("bad.csv:3: y 'north' is not a number")) << Describe(r);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << Describe(r);

  const std::string dup = WriteFile("dup.csv", "T1,R1,1,2\nT1,R1,3,4\n");
  const CliResult d = RunCliAgainst(*server_, {"trees", "import", "--orchard", "o", dup});
  EXPECT_NE(d.exit_code, 0);
  EXPECT_THAT(d.err, HasSubstr("dup.csv:2: tree_id 'T1' repeats line 1")) << Describe(d);

  // Nothing was imported (nor the orchard created).
  v1::ListTreesResponse listed;
  EXPECT_EQ(ListTrees(*api_, "o", &listed).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(TreesTest, ViewerCannotImportButCanList) {
  const std::string csv = WriteFile("t.csv", "T1,R1,1,2\n");
  ASSERT_EQ(RunCliAgainst(*server_, {"trees", "import", "--orchard", "o", csv}).exit_code, 0);
  const std::string viewer = CreateToken(v1::ROLE_VIEWER, "");

  const CliResult r = RunCliAgainst(*server_, {"trees", "import", "--orchard", "o", csv}, viewer);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_THAT(r.err, HasSubstr("(PERMISSION_DENIED)")) << Describe(r);

  ApiClient as_viewer = Client(viewer);
  v1::ImportTreesRequest request;
  request.set_orchard("o");
  v1::Tree* t = request.add_trees();
  t->set_id("T9");
  t->add_position(1);
  t->add_position(2);
  v1::ImportTreesResponse response;
  EXPECT_EQ(
      as_viewer.orchards().ImportTrees(as_viewer.Context().get(), request, &response).error_code(),
      grpc::StatusCode::PERMISSION_DENIED);
  v1::ListTreesResponse listed;
  ASSERT_TRUE(ListTrees(as_viewer, "o", &listed).ok());
  EXPECT_EQ(listed.trees_size(), 1);

  // An uploader scoped to another orchard may not import here either.
  const std::string other = CreateToken(v1::ROLE_UPLOADER, "elsewhere");
  ApiClient scoped = Client(other);
  EXPECT_EQ(scoped.orchards().ImportTrees(scoped.Context().get(), request, &response).error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
}

TEST_F(TreesTest, GrpcValidation) {
  auto import = [&](const v1::ImportTreesRequest& request) {
    v1::ImportTreesResponse response;
    return api_->orchards().ImportTrees(api_->Context().get(), request, &response);
  };
  v1::ImportTreesRequest request;
  request.set_orchard("o");
  EXPECT_EQ(import(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);  // no trees
  v1::Tree* t = request.add_trees();
  t->set_id("T1");
  grpc::Status s = import(request);  // no position
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("trees[0] (T1)"));
  t->add_position(1);
  EXPECT_EQ(import(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);  // 1 number
  t->add_position(std::numeric_limits<double>::quiet_NaN());
  EXPECT_EQ(import(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);  // NaN
  t->set_position(1, 2);
  t->set_lat(91);
  t->set_has_latlon(true);
  EXPECT_EQ(import(request).error_code(), grpc::StatusCode::INVALID_ARGUMENT);  // lat range
  t->set_lat(45);
  *request.add_trees() = *t;
  s = import(request);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("appears twice"));
  request.mutable_trees()->RemoveLast();
  EXPECT_TRUE(import(request).ok());
}

TEST_F(TreesTest, RestImportAndErrors) {
  const std::string token = server_->admin_token();
  const httplib::Result ok = RestPost("/v1/orchards/resty/trees:import",
                                      R"({"trees": [{"id": "A1", "row": "R1", "position": [1, 2]},
                    {"id": "A2", "row": "R1", "lat": 46.5, "lon": 11.0}], "replace": true})",
                                      token);
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200) << ok->body;
  const json body = json::parse(ok->body);
  EXPECT_EQ(body["orchard"], "resty");
  EXPECT_EQ(body["tree_count"], 2);

  const httplib::Result listed = RestGet("/v1/orchards/resty/trees", token);
  ASSERT_TRUE(listed);
  const json trees = json::parse(listed->body)["trees"];
  ASSERT_EQ(trees.size(), 2u);
  EXPECT_EQ(trees[1]["has_latlon"], true);  // lat/lon without the flag count too
  EXPECT_EQ(trees[1]["lat"], 46.5);

  const httplib::Result bad =
      RestPost("/v1/orchards/resty/trees:import",
               R"({"trees": [{"id": "bad id", "position": [1, 2]}]})", token);
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400) << bad->body;
  EXPECT_THAT(bad->body, HasSubstr("bad id"));

  const std::string viewer = CreateToken(v1::ROLE_VIEWER, "");
  const httplib::Result denied =
      RestPost("/v1/orchards/resty/trees:import",
               R"({"trees": [{"id": "A3", "position": [1, 2]}]})", viewer);
  ASSERT_TRUE(denied);
  EXPECT_EQ(denied->status, 403) << denied->body;

  const httplib::Result missing = RestGet("/v1/orchards/nowhere/trees", token);
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);

  const httplib::Result spec = RestGet("/v1/openapi.json", token);
  ASSERT_TRUE(spec);
  const json doc = json::parse(spec->body);
  EXPECT_TRUE(doc["paths"].contains("/v1/orchards/{orchard}/trees:import"));
  EXPECT_TRUE(doc["paths"].contains("/v1/orchards/{orchard}/trees"));
}

TEST_F(TreesTest, UploadParamsShowInTheJob) {
  const std::string bag = MakeBag("s.bag");
  const std::string file = WriteFile("p.json", R"({"segmentation.backend": "onnx"})");
  const CliResult up =
      RunCliAgainst(*server_, {"--json", "upload", bag, "--orchard", "p", "--date", "2024-06-12",
                               "--params-file", file, "--param", "segmentation.backend=builtin",
                               "--param", "fusion.depth_gating=false"});
  ASSERT_EQ(up.exit_code, 0) << Describe(up);
  const std::string job = json::parse(up.out)["job"];

  const CliResult show = RunCliAgainst(*server_, {"--json", "jobs", "show", job});
  ASSERT_EQ(show.exit_code, 0) << Describe(show);
  EXPECT_EQ(json::parse(show.out)["parameters"],
            json({{"segmentation.backend", "builtin"}, {"fusion.depth_gating", false}}))
      << show.out;

  v1::Job got;
  ASSERT_TRUE(api_->GetJob(job, &got).ok());
  ASSERT_EQ(got.parameters().fields().count("fusion.depth_gating"), 1u);
  EXPECT_FALSE(got.parameters().fields().at("fusion.depth_gating").bool_value());

  const httplib::Result rest = RestGet("/v1/jobs/" + job, server_->admin_token());
  ASSERT_TRUE(rest);
  EXPECT_EQ(json::parse(rest->body)["job"]["parameters"]["segmentation.backend"], "builtin");

  // Without parameters the job has none.
  TestBagOptions other_content;
  other_content.seed = 5;
  const std::string plain = MakeBag("plain.bag", other_content);
  const CliResult up2 = RunCliAgainst(
      *server_, {"--json", "upload", plain, "--orchard", "p", "--date", "2024-06-13"});
  ASSERT_EQ(up2.exit_code, 0) << Describe(up2);
  const CliResult show2 = RunCliAgainst(
      *server_, {"--json", "jobs", "show", json::parse(up2.out)["job"].get<std::string>()});
  EXPECT_EQ(json::parse(show2.out)["parameters"], json::object());
}

TEST_F(TreesTest, CreateSessionRejectsNestedOrNonObjectParameters) {
  const std::string bag = MakeBag("n.bag");
  const CliResult nested = RunCliAgainst(*server_, {"upload", bag, "--orchard", "n", "--date",
                                                    "2024-06-12", "--param", "a={\"b\": 1}"});
  EXPECT_NE(nested.exit_code, 0);
  EXPECT_THAT(nested.err, HasSubstr("parameter 'a' holds an object")) << Describe(nested);
  EXPECT_THAT(nested.err, HasSubstr("(INVALID_ARGUMENT)"));

  const httplib::Result rest = RestPost(
      "/v1/sessions",
      R"({"orchard": "n", "date": "2024-06-12", "uploads": ["uploads/U1"], "parameters": 5})",
      server_->admin_token());
  ASSERT_TRUE(rest);
  EXPECT_EQ(rest->status, 400) << rest->body;
}

}  // namespace
}  // namespace orchard::integration
