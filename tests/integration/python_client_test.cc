// client/python/orchard_client.py (REST, tus-style upload) against the real server.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "client/cli/sha256_file.h"
#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

using ::testing::HasSubstr;

class PythonClientTest : public ServerTest {
 protected:
  CliResult RunPython(std::vector<std::string> args, const std::string& token = "") {
    args.insert(args.begin(), {"/usr/bin/python3", PYTHON_CLIENT_PATH, "--url",
                               "http://" + server_->http_address(), "--token",
                               token.empty() ? server_->admin_token() : token});
    return RunProgram(args);
  }
};

TEST_F(PythonClientTest, UploadsWaitsAndReadsCounts) {
  const std::string bag = MakeBag("py.bag", OptionsForSize(3 * kChunkBytes, 41));
  const CliResult up = RunPython(
      {"upload", bag, "--orchard", "py", "--date", "2024-06-12", "--row", "R2", "--wait"});
  ASSERT_EQ(up.exit_code, 0) << Describe(up);
  const auto result = nlohmann::json::parse(up.out);
  EXPECT_EQ(result["state"], "succeeded");
  v1::Session session;
  ASSERT_TRUE(api_->GetSession(result["session"].get<std::string>(), &session).ok());
  EXPECT_EQ(session.row(), "R2");
  ASSERT_EQ(session.bags_size(), 1);
  EXPECT_EQ(session.bags(0).sha256(), *cli::Sha256File(bag));

  const CliResult counts = RunPython({"counts", "--orchard", "py", "--by", "tree"});
  ASSERT_EQ(counts.exit_code, 0) << Describe(counts);
  const auto c = nlohmann::json::parse(counts.out);
  EXPECT_TRUE(c.contains("rows"));
  EXPECT_TRUE(c.contains("total"));
}

TEST_F(PythonClientTest, ResumesAnUploadStartedElsewhere) {
  const std::string bag = MakeBag("half.bag", OptionsForSize(4 * kChunkBytes, 42));
  const int64_t size = static_cast<int64_t>(std::filesystem::file_size(bag));
  const std::string sha = *cli::Sha256File(bag);
  ASSERT_TRUE(api_->CreateOrchard("pyresume").ok());
  v1::Upload upload;
  ASSERT_TRUE(api_->CreateUpload("pyresume", bag, sha, &upload).ok());
  api_->WriteThenDrop(upload, bag, 0, 2 * kChunkBytes, std::chrono::seconds(15));
  v1::QueryWriteStatusResponse before;
  ASSERT_TRUE(api_->QueryWriteStatus(upload.name(), &before).ok());
  EXPECT_EQ(before.committed_size(), 2 * kChunkBytes);

  const CliResult up = RunPython({"upload", bag, "--orchard", "pyresume", "--date", "2024-06-12"});
  ASSERT_EQ(up.exit_code, 0) << Describe(up);
  v1::QueryWriteStatusResponse after;
  ASSERT_TRUE(api_->QueryWriteStatus(upload.name(), &after).ok());
  EXPECT_TRUE(after.complete());
  EXPECT_EQ(after.committed_size(), size);
  EXPECT_EQ(CountStoredCopies(server_->data_dir(), size, sha), 1);
}

TEST_F(PythonClientTest, WrongTokenIsAOneLineError) {
  const CliResult r = RunPython({"orchards"}, "wrong-token");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_THAT(r.err, HasSubstr("orchard_client: error: "));
  EXPECT_THAT(r.err, HasSubstr("HTTP 401"));
}

}  // namespace
}  // namespace orchard::integration
