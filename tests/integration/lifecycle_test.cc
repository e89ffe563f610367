// Process lifecycle: kill -9 during a job, SIGTERM, restart on the same data.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "client/cli/sha256_file.h"
#include "tests/integration/cli_runner.h"
#include "tests/integration/server_test.h"
#include "tests/integration/sqlite_probe.h"

namespace orchard::integration {
namespace {

// Jobs sleep in every stage, so one is reliably running when the test acts.
class SlowJobTest : public ServerTest {
 protected:
  std::vector<std::string> ServerArgs() const override { return {"--job-stage-delay-ms", "1500"}; }

  // Uploads a bag as a session; returns its CreateSessionResponse.
  v1::CreateSessionResponse StartSession(const std::string& orchard, const std::string& bag) {
    const grpc::Status made = api_->CreateOrchard(orchard);
    EXPECT_TRUE(made.ok() || made.error_code() == grpc::StatusCode::ALREADY_EXISTS)
        << StatusText(made);
    auto upload = api_->UploadFile(orchard, bag);
    EXPECT_TRUE(upload.ok()) << upload.status();
    v1::CreateSessionResponse created;
    if (!upload.ok()) return created;
    const grpc::Status s = api_->CreateSession(orchard, "2024-06-12", {upload->name()}, &created);
    EXPECT_TRUE(s.ok()) << StatusText(s);
    return created;
  }
};

TEST_F(SlowJobTest, KilledDuringAJobCompletesAfterRestartWithoutDuplicates) {
  const std::string bag = MakeBag("crash.bag");
  const std::string sha = *cli::Sha256File(bag);
  const v1::CreateSessionResponse created = StartSession("crash", bag);
  ASSERT_FALSE(created.job().empty());

  auto running = api_->WaitForJob(created.job(), std::chrono::seconds(60), v1::JOB_STATE_RUNNING);
  ASSERT_TRUE(running.ok()) << running.status();
  server_->Kill();  // SIGKILL: no chance to checkpoint.

  RestartServer();
  auto job = api_->WaitForJob(created.job(), std::chrono::seconds(180));
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->state(), v1::JOB_STATE_SUCCEEDED) << job->error().message();
  EXPECT_GE(job->attempts(), 2);

  // One session, one localization job for it, and each topic recorded once.
  std::vector<v1::Session> sessions;
  ASSERT_TRUE(api_->ListSessions("crash", &sessions).ok());
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].state(), v1::SESSION_STATE_DONE);
  std::vector<v1::Job> jobs;
  ASSERT_TRUE(api_->ListJobs("crash", created.session().id(), &jobs).ok());
  int localize_jobs = 0;
  for (const auto& j : jobs) localize_jobs += j.kind() == v1::JOB_KIND_LOCALIZE ? 1 : 0;
  EXPECT_EQ(localize_jobs, 1);
  auto topics = QueryInt(server_->data_dir() + "/orchard.db",
                         "SELECT COUNT(*) FROM bag_topics WHERE bag_id = "
                         "(SELECT id FROM bags WHERE sha256 = ?1)",
                         sha);
  ASSERT_TRUE(topics.ok()) << topics.status();
  EXPECT_EQ(*topics, kTestBagTopics);

  v1::ExportResponse exported;
  ASSERT_TRUE(api_->Export("crash", &exported).ok());
  ASSERT_EQ(exported.sessions_size(), 1);
  EXPECT_EQ(exported.sessions(0).session().id(), created.session().id());
}

TEST_F(SlowJobTest, CancelStopsARunningJob) {
  const v1::CreateSessionResponse created = StartSession("cancel", MakeBag("cancel.bag"));
  ASSERT_FALSE(created.job().empty());
  auto running = api_->WaitForJob(created.job(), std::chrono::seconds(60), v1::JOB_STATE_RUNNING);
  ASSERT_TRUE(running.ok()) << running.status();

  const CliResult cancel = RunCliAgainst(*server_, {"--json", "jobs", "cancel", created.job()});
  ASSERT_EQ(cancel.exit_code, 0) << Describe(cancel);
  const CliResult watch = RunCliAgainst(*server_, {"--json", "jobs", "watch", created.job()});
  EXPECT_EQ(watch.exit_code, 1) << Describe(watch);
  const auto job = nlohmann::json::parse(watch.out);
  EXPECT_EQ(job["state"], "cancelled");
  EXPECT_THAT(watch.err, ::testing::HasSubstr("orchard: error: job " + created.job()));
}

// Stages that sleep 3 s at their start, so a test can act while a job's stream is about to run.
class LongStageTest : public SlowJobTest {
 protected:
  std::vector<std::string> ServerArgs() const override { return {"--job-stage-delay-ms", "3000"}; }
};

// The camera stopped after the first image: 200 scans follow with one more image. The stream's
// scans reach checkpoints too, so a cancel stops the job during the stream, not after it.
TEST_F(LongStageTest, ACancelDuringAStretchOfScansWithoutImagesStopsTheStream) {
  TestBagOptions options;
  options.duration_s = 20.0;
  options.camera_hz = 0.1;
  const v1::CreateSessionResponse created = StartSession("scans", MakeBag("scans.bag", options));
  ASSERT_FALSE(created.job().empty());
  bool streaming = false;
  for (int i = 0; i < 1200 && !streaming; ++i) {
    v1::Job job;
    ASSERT_TRUE(api_->GetJob(created.job(), &job).ok());
    ASSERT_FALSE(job.state() == v1::JOB_STATE_SUCCEEDED || job.state() == v1::JOB_STATE_FAILED);
    streaming = job.progress().stage() == "stream";
    if (!streaming) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_TRUE(streaming);
  const CliResult cancel = RunCliAgainst(*server_, {"--json", "jobs", "cancel", created.job()});
  ASSERT_EQ(cancel.exit_code, 0) << Describe(cancel);
  auto job = api_->WaitForJob(created.job(), std::chrono::seconds(120));
  ASSERT_TRUE(job.ok()) << job.status();
  EXPECT_EQ(job->state(), v1::JOB_STATE_CANCELLED);
  EXPECT_THAT(job->error().message(), ::testing::HasSubstr("during stage 'stream'"));
}

// Slow jobs under a time limit shorter than them: each fails naming the limit, its session is
// failed and empty, and the worker goes on to the orchard's next job.
class TimeLimitTest : public SlowJobTest {
 protected:
  std::vector<std::string> ServerArgs() const override {
    return {"--job-stage-delay-ms", "1500", "--job-time-limit-s", "2"};
  }
};

TEST_F(TimeLimitTest, AJobPastItsTimeLimitFailsNamingItAndTheQueueGoesOn) {
  const std::string bag = MakeBag("limit.bag");
  const std::string first = StartSession("limit", bag).job();
  const std::string second = StartSession("limit", bag).job();
  ASSERT_FALSE(first.empty() || second.empty());
  for (const std::string& id : {first, second}) {
    auto job = api_->WaitForJob(id, std::chrono::seconds(120));
    ASSERT_TRUE(job.ok()) << job.status();
    EXPECT_EQ(job->state(), v1::JOB_STATE_FAILED);
    EXPECT_EQ(job->error().code(), static_cast<int>(grpc::StatusCode::DEADLINE_EXCEEDED));
    EXPECT_THAT(job->error().message(), ::testing::HasSubstr("time limit of 2 s"));
    EXPECT_THAT(job->error().message(), ::testing::HasSubstr("--job-time-limit-s"));
    v1::Session session;
    ASSERT_TRUE(api_->GetSession(job->session(), &session).ok());
    EXPECT_EQ(session.state(), v1::SESSION_STATE_FAILED);
    EXPECT_EQ(session.fruit_count(), 0);
  }
  EXPECT_TRUE(HealthServing());
}

TEST(ServerFlagsTest, ANegativeJobTimeLimitIsRefusedAtStart) {
  const std::string dir = ::testing::TempDir() + "/orchardd_bad_limit";
  const std::string command = std::string(ORCHARDD_PATH) + " --data-dir " + dir +
                              " --grpc-addr 127.0.0.1:0 --http-addr 127.0.0.1:0" +
                              " --job-time-limit-s -1 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buffer[512];
  while (fgets(buffer, sizeof buffer, pipe) != nullptr) out += buffer;
  const int status = pclose(pipe);
  EXPECT_NE(status, 0) << out;
  EXPECT_THAT(out, ::testing::HasSubstr("--job-time-limit-s must be >= 0")) << out;
}

// Two workers, slow jobs: one orchard's jobs wait for each other, another orchard's run beside.
class TwoWorkersTest : public SlowJobTest {
 protected:
  std::vector<std::string> ServerArgs() const override {
    return {"--workers", "2", "--job-stage-delay-ms", "400"};
  }

  int64_t JobTime(const std::string& job, const char* column) {
    auto t = QueryInt(server_->data_dir() + "/orchard.db",
                      std::string("SELECT ") + column + " FROM jobs WHERE id = CAST(?1 AS INTEGER)",
                      job.substr(1));
    EXPECT_TRUE(t.ok()) << t.status();
    return t.ok() ? *t : 0;
  }
};

TEST_F(TwoWorkersTest, AnOrchardsJobsRunInTurnOtherOrchardsBeside) {
  const std::string bag = MakeBag("workers.bag");
  const std::string a1 = StartSession("a", bag).job();
  const std::string a2 = StartSession("a", bag).job();
  const std::string b1 = StartSession("b", bag).job();
  ASSERT_FALSE(a1.empty() || a2.empty() || b1.empty());
  for (const std::string& job : {a1, a2, b1}) {
    auto done = api_->WaitForJob(job, std::chrono::seconds(180));
    ASSERT_TRUE(done.ok()) << done.status();
    EXPECT_EQ(done->state(), v1::JOB_STATE_SUCCEEDED) << done->error().message();
  }
  EXPECT_GE(JobTime(a2, "start_time"), JobTime(a1, "end_time"));
  EXPECT_LT(JobTime(b1, "start_time"), JobTime(a1, "end_time"));
}

class RestartTest : public ServerTest {};

TEST_F(RestartTest, SigtermExitsZeroAndARestartServesTheSameData) {
  const std::string bag = MakeBag("keep.bag");
  const CliResult upload = RunCliAgainst(
      *server_, {"--json", "upload", bag, "--orchard", "keep", "--date", "2024-06-12", "--wait"});
  ASSERT_EQ(upload.exit_code, 0) << Describe(upload);
  const auto uploaded = nlohmann::json::parse(upload.out);
  ASSERT_EQ(uploaded["state"], "succeeded");

  const std::string export_before = ScratchFile("before.json");
  const CliResult before = RunCliAgainst(
      *server_, {"export", "--orchard", "keep", "--format", "json", "--out", export_before});
  ASSERT_EQ(before.exit_code, 0) << Describe(before);
  const CliResult jobs_before = RunCliAgainst(*server_, {"--json", "jobs", "list"});
  ASSERT_EQ(jobs_before.exit_code, 0) << Describe(jobs_before);
  const std::string old_token = server_->admin_token();

  EXPECT_EQ(server_->Terminate(), 0) << server_->Log();
  RestartServer();
  EXPECT_EQ(server_->admin_token(), old_token);

  const std::string export_after = ScratchFile("after.json");
  const CliResult after = RunCliAgainst(
      *server_, {"export", "--orchard", "keep", "--format", "json", "--out", export_after});
  ASSERT_EQ(after.exit_code, 0) << Describe(after);
  std::ifstream a(export_before), b(export_after);
  const auto json_before = nlohmann::json::parse(a);
  const auto json_after = nlohmann::json::parse(b);
  EXPECT_EQ(json_before, json_after);
  ASSERT_EQ(json_after["sessions"].size(), 1u);
  EXPECT_EQ(json_after["sessions"][0]["id"], uploaded["session"]);

  const CliResult jobs_after = RunCliAgainst(*server_, {"--json", "jobs", "list"});
  ASSERT_EQ(jobs_after.exit_code, 0) << Describe(jobs_after);
  EXPECT_EQ(nlohmann::json::parse(jobs_before.out), nlohmann::json::parse(jobs_after.out));

  // The restarted server still takes new work.
  TestBagOptions other;
  other.seed = 5;
  const CliResult more =
      RunCliAgainst(*server_, {"--json", "upload", MakeBag("more.bag", other), "--orchard", "keep",
                               "--date", "2024-06-19", "--wait"});
  EXPECT_EQ(more.exit_code, 0) << Describe(more);
}

}  // namespace
}  // namespace orchard::integration
