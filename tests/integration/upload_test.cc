// Resumable, checksummed, content-addressed upload against the real orchardd.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "client/cli/sha256_file.h"
#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"
#include "tests/integration/sqlite_probe.h"

namespace orchard::integration {
namespace {

using ::testing::HasSubstr;

class UploadTest : public ServerTest {};

TEST_F(UploadTest, TruncatedUploadResumesFromCommittedOffset) {
  const std::string bag = MakeBag("big.bag", OptionsForSize(6 * kChunkBytes, 11));
  const int64_t size = static_cast<int64_t>(std::filesystem::file_size(bag));
  const std::string sha = *cli::Sha256File(bag);
  const int64_t chunks = (size + kChunkBytes - 1) / kChunkBytes;
  ASSERT_GE(chunks, 6);
  const int64_t half = (chunks / 2) * kChunkBytes;

  ASSERT_TRUE(api_->CreateOrchard("resume").ok());
  v1::Upload upload;
  ASSERT_TRUE(api_->CreateUpload("resume", bag, sha, &upload).ok());
  EXPECT_THAT(upload.name(), ::testing::StartsWith("uploads/"));
  EXPECT_EQ(upload.committed_size(), 0);
  EXPECT_FALSE(upload.complete());

  // Half the chunks, then the connection drops.
  const grpc::Status dropped = api_->WriteThenDrop(upload, bag, 0, half, std::chrono::seconds(15));
  EXPECT_FALSE(dropped.ok());

  v1::QueryWriteStatusResponse status;
  ASSERT_TRUE(api_->QueryWriteStatus(upload.name(), &status).ok());
  EXPECT_EQ(status.committed_size(), half);
  EXPECT_FALSE(status.complete());

  // A partial upload never becomes a session.
  v1::CreateSessionResponse refused;
  const grpc::Status partial =
      api_->CreateSession("resume", "2024-06-12", {upload.name()}, &refused);
  EXPECT_FALSE(partial.ok());
  std::vector<v1::Session> sessions;
  ASSERT_TRUE(api_->ListSessions("resume", &sessions).ok());
  EXPECT_TRUE(sessions.empty());

  // Announcing the same content again hands back the unfinished upload.
  v1::Upload again;
  ASSERT_TRUE(api_->CreateUpload("resume", bag, sha, &again).ok());
  EXPECT_EQ(again.name(), upload.name());
  EXPECT_EQ(again.committed_size(), half);

  v1::WriteResponse finished;
  const grpc::Status rest =
      api_->WriteRange(upload, bag, status.committed_size(), size, /*finish=*/true, &finished);
  ASSERT_TRUE(rest.ok()) << StatusText(rest);
  EXPECT_EQ(finished.committed_size(), size);
  EXPECT_TRUE(finished.upload().complete());

  v1::CreateSessionResponse created;
  const grpc::Status session =
      api_->CreateSession("resume", "2024-06-12", {upload.name()}, &created);
  ASSERT_TRUE(session.ok()) << StatusText(session);
  ASSERT_EQ(created.session().bags_size(), 1);
  EXPECT_EQ(created.session().bags(0).sha256(), sha);
  EXPECT_EQ(created.session().bags(0).size_bytes(), size);
  // The stored bytes are the file's bytes.
  EXPECT_EQ(CountStoredCopies(server_->data_dir(), size, sha), 1);

  auto job = api_->WaitForJob(created.job(), std::chrono::seconds(120));
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->state(), v1::JOB_STATE_SUCCEEDED) << job->error().message();
}

TEST_F(UploadTest, CliResumesAnUnfinishedUpload) {
  const std::string bag = MakeBag("cli.bag", OptionsForSize(4 * kChunkBytes, 12));
  const int64_t size = static_cast<int64_t>(std::filesystem::file_size(bag));
  const std::string sha = *cli::Sha256File(bag);
  ASSERT_TRUE(api_->CreateOrchard("cliresume").ok());
  v1::Upload upload;
  ASSERT_TRUE(api_->CreateUpload("cliresume", bag, sha, &upload).ok());
  api_->WriteThenDrop(upload, bag, 0, 2 * kChunkBytes, std::chrono::seconds(15));

  const CliResult r = RunCliAgainst(*server_, {"--json", "upload", bag, "--orchard", "cliresume",
                                               "--date", "2024-06-13", "--wait"});
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_THAT(r.err, HasSubstr("resuming cli.bag at offset " + std::to_string(2 * kChunkBytes)));
  const auto out = nlohmann::json::parse(r.out);
  EXPECT_EQ(out["state"], "succeeded");
  EXPECT_EQ(out["bags"][0]["upload"], upload.name());
  v1::Session session;
  ASSERT_TRUE(api_->GetSession(out["session"].get<std::string>(), &session).ok());
  ASSERT_EQ(session.bags_size(), 1);
  EXPECT_EQ(session.bags(0).sha256(), sha);
  EXPECT_EQ(CountStoredCopies(server_->data_dir(), size, sha), 1);
}

TEST_F(UploadTest, CliUploadSurvivesAServerCrash) {
  // The same gRPC port across the restart, so the running CLI can reconnect.
  server_->Kill();
  server_->set_grpc_port(UnusedPort());
  RestartServer();
  const std::string path = ScratchFile("large.bin");
  const int64_t size = int64_t{256} << 20;
  WriteGarbageFile(path, size, 51);
  const std::string sha = *cli::Sha256File(path);

  ChildProgram cli(CliArgsAgainst(
      *server_, {"--json", "upload", path, "--orchard", "crashy", "--date", "2024-06-12"}));
  // Kill the server once part of the file is committed.
  const std::string db = server_->data_dir() + "/orchard.db";
  int64_t committed = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (committed < 16 * kChunkBytes && std::chrono::steady_clock::now() < deadline) {
    auto open = QueryInt(db,
                         "SELECT COALESCE(MAX(committed_size), 0) FROM uploads "
                         "WHERE state = 'open'");
    if (open.ok()) committed = *open;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_GE(committed, 16 * kChunkBytes) << cli.StderrSoFar();
  server_->Kill();
  RestartServer();

  const CliResult r = cli.Wait(std::chrono::seconds(300));
  ASSERT_EQ(r.exit_code, 0) << Describe(r);
  EXPECT_THAT(r.err, HasSubstr("resuming large.bin at offset ")) << r.err;
  const auto out = nlohmann::json::parse(r.out);
  EXPECT_GE(out["bags"][0]["resumes"].get<int>(), 1);
  v1::Session session;
  ASSERT_TRUE(api_->GetSession(out["session"].get<std::string>(), &session).ok());
  ASSERT_EQ(session.bags_size(), 1);
  EXPECT_EQ(session.bags(0).sha256(), sha);
  EXPECT_EQ(CountStoredCopies(server_->data_dir(), size, sha), 1);
}

TEST_F(UploadTest, ChecksumMismatchIsRejected) {
  const std::string bag = MakeBag("mismatch.bag", OptionsForSize(2 * kChunkBytes, 13));
  const int64_t size = static_cast<int64_t>(std::filesystem::file_size(bag));
  const std::string wrong_sha = cli::Sha256Hex("not the content of the bag");
  ASSERT_NE(wrong_sha, *cli::Sha256File(bag));

  ASSERT_TRUE(api_->CreateOrchard("mismatch").ok());
  v1::Upload upload;
  ASSERT_TRUE(api_->CreateUpload("mismatch", bag, wrong_sha, &upload).ok());
  v1::WriteResponse response;
  const grpc::Status finish = api_->WriteRange(upload, bag, 0, size, /*finish=*/true, &response);
  ASSERT_FALSE(finish.ok());
  EXPECT_NE(finish.error_code(), grpc::StatusCode::UNAVAILABLE);
  EXPECT_THAT(Lower(finish.error_message()),
              ::testing::AnyOf(HasSubstr("sha-256"), HasSubstr("sha256"), HasSubstr("checksum")))
      << finish.error_message();

  v1::QueryWriteStatusResponse status;
  if (api_->QueryWriteStatus(upload.name(), &status).ok()) {
    EXPECT_FALSE(status.complete());
  }
  v1::CreateSessionResponse created;
  EXPECT_FALSE(api_->CreateSession("mismatch", "2024-06-12", {upload.name()}, &created).ok());
  std::vector<v1::Session> sessions;
  ASSERT_TRUE(api_->ListSessions("mismatch", &sessions).ok());
  EXPECT_TRUE(sessions.empty());
  EXPECT_EQ(CountStoredCopies(server_->data_dir(), size, wrong_sha), 0);
}

TEST_F(UploadTest, SameFileUploadedTwiceIsStoredOnce) {
  const std::string bag = MakeBag("twice.bag", OptionsForSize(2 * kChunkBytes, 14));
  const int64_t size = static_cast<int64_t>(std::filesystem::file_size(bag));
  const std::string sha = *cli::Sha256File(bag);

  const CliResult first = RunCliAgainst(
      *server_, {"--json", "upload", bag, "--orchard", "twice", "--date", "2024-06-12"});
  ASSERT_EQ(first.exit_code, 0) << Describe(first);
  const CliResult second = RunCliAgainst(
      *server_, {"--json", "upload", bag, "--orchard", "twice", "--date", "2024-06-19"});
  ASSERT_EQ(second.exit_code, 0) << Describe(second);
  const auto a = nlohmann::json::parse(first.out);
  const auto b = nlohmann::json::parse(second.out);
  EXPECT_FALSE(a["bags"][0]["already_stored"].get<bool>());
  EXPECT_TRUE(b["bags"][0]["already_stored"].get<bool>());
  EXPECT_NE(a["session"], b["session"]);

  v1::Session s1, s2;
  ASSERT_TRUE(api_->GetSession(a["session"].get<std::string>(), &s1).ok());
  ASSERT_TRUE(api_->GetSession(b["session"].get<std::string>(), &s2).ok());
  ASSERT_EQ(s1.bags_size(), 1);
  ASSERT_EQ(s2.bags_size(), 1);
  EXPECT_EQ(s1.bags(0).id(), s2.bags(0).id());
  EXPECT_EQ(CountStoredCopies(server_->data_dir(), size, sha), 1);
  auto rows = QueryInt(server_->data_dir() + "/orchard.db",
                       "SELECT COUNT(*) FROM bags WHERE sha256 = ?1", sha);
  ASSERT_TRUE(rows.ok()) << rows.status();
  EXPECT_EQ(*rows, 1);
}

}  // namespace
}  // namespace orchard::integration
