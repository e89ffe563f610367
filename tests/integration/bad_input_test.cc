// Bags the job cannot process fail with a message that names the problem,
// and the server stays healthy.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "client/cli/sha256_file.h"
#include "tests/integration/server_test.h"

namespace orchard::integration {
namespace {

class BadInputTest : public ServerTest {
 protected:
  // Uploads `path` as a one-bag session and waits for its job to end.
  v1::Job UploadAndWait(const std::string& orchard, const std::string& path) {
    EXPECT_TRUE(api_->CreateOrchard(orchard).ok());
    auto upload = api_->UploadFile(orchard, path);
    EXPECT_TRUE(upload.ok()) << upload.status();
    if (!upload.ok()) return {};
    EXPECT_TRUE(upload->complete());
    v1::CreateSessionResponse created;
    const grpc::Status s = api_->CreateSession(orchard, "2024-06-12", {upload->name()}, &created);
    EXPECT_TRUE(s.ok()) << StatusText(s);
    auto job = api_->WaitForJob(created.job(), std::chrono::seconds(120));
    EXPECT_TRUE(job.ok()) << job.status();
    return job.ok() ? *job : v1::Job();
  }

  // The job's session is failed and holds no fruit.
  void ExpectSessionFailedEmpty(const v1::Job& job) {
    v1::Session session;
    ASSERT_TRUE(api_->GetSession(job.session(), &session).ok());
    EXPECT_EQ(session.state(), v1::SESSION_STATE_FAILED);
    EXPECT_EQ(session.fruit_count(), 0);
  }

  // The server still answers health checks and still processes a good bag.
  void ExpectStillHealthy() {
    EXPECT_TRUE(HealthServing());
    auto healthz = RestGet("/healthz", "");
    ASSERT_TRUE(healthz);
    EXPECT_EQ(healthz->status, 200);
    const v1::Job good = UploadAndWait("good", MakeBag("good.bag"));
    EXPECT_EQ(good.state(), v1::JOB_STATE_SUCCEEDED) << good.error().message();
  }
};

bool Mentions(const std::string& message, const char* pattern) {
  return std::regex_search(message, std::regex(pattern, std::regex::icase));
}

TEST_F(BadInputTest, GarbageFileFailsTheJobWithAClearMessage) {
  const std::string path = ScratchFile("garbage.bag");
  WriteGarbageFile(path, 300000, 21);
  const v1::Job job = UploadAndWait("garbage", path);
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_NE(job.error().code(), 0);
  EXPECT_TRUE(Mentions(job.error().message(), "not a ROS1? bag|corrupt|invalid bag|unreadable"))
      << job.error().message();
  v1::Session session;
  ASSERT_TRUE(api_->GetSession(job.session(), &session).ok());
  EXPECT_EQ(session.state(), v1::SESSION_STATE_FAILED);
  ExpectStillHealthy();
}

TEST_F(BadInputTest, TruncatedBagFailsTheJobWithAClearMessage) {
  const std::string full = MakeBag("full.bag", OptionsForSize(1 << 20, 22));
  const std::string path = ScratchFile("truncated.bag");
  WriteTruncatedCopy(full, path, 0.6);
  const v1::Job job = UploadAndWait("truncated", path);
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_NE(job.error().code(), 0);
  EXPECT_TRUE(Mentions(job.error().message(), "truncat|unindexed|index|incomplete|corrupt"))
      << job.error().message();
  ExpectStillHealthy();
}

TEST_F(BadInputTest, EmptyFileIsRefusedOrFailsTheJob) {
  const std::string path = ScratchFile("empty.bag");
  WriteGarbageFile(path, 0, 23);
  ASSERT_TRUE(api_->CreateOrchard("empty").ok());
  v1::Upload upload;
  const grpc::Status created = api_->CreateUpload("empty", path, cli::Sha256Hex(""), &upload);
  if (!created.ok()) {
    // Refusing an empty bag up front is as good as failing its job.
    EXPECT_EQ(created.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << StatusText(created);
    EXPECT_FALSE(created.error_message().empty());
  } else {
    const v1::Job job = UploadAndWait("empty", path);
    EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
    EXPECT_FALSE(job.error().message().empty());
  }
  ExpectStillHealthy();
}

// Bags that read fine but lack what the localization needs: the job fails naming the
// missing stream or the problem, the session is failed, nothing is stored, the server stays up.
TEST_F(BadInputTest, BagWithoutOdometryFailsNamingIt) {
  TestBagOptions o;
  o.odometry = false;
  const v1::Job job = UploadAndWait("no-odometry", MakeBag("no-odometry.bag", o));
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_TRUE(Mentions(job.error().message(), "odometry")) << job.error().message();
  ExpectStillHealthy();
}

TEST_F(BadInputTest, BagWithoutExtrinsicFailsNamingIt) {
  TestBagOptions o;
  o.tf_static = false;
  const v1::Job job = UploadAndWait("no-tf", MakeBag("no-tf.bag", o));
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_TRUE(Mentions(job.error().message(), "extrinsic")) << job.error().message();
  EXPECT_TRUE(Mentions(job.error().message(), "tf_static")) << job.error().message();
  ExpectSessionFailedEmpty(job);
  ExpectStillHealthy();
}

TEST_F(BadInputTest, UnsupportedImageEncodingFailsNamingTopicAndEncoding) {
  TestBagOptions o;
  o.image_encoding = "yuv422";
  const v1::Job job = UploadAndWait("yuv", MakeBag("yuv.bag", o));
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_TRUE(Mentions(job.error().message(), "yuv422")) << job.error().message();
  EXPECT_TRUE(Mentions(job.error().message(), "/spinnaker/image_raw")) << job.error().message();
  ExpectStillHealthy();
}

// The public dataset's raw bags carry Ouster packets: such a bag is processed, and one whose
// metadata does not parse fails naming the metadata topic, with nothing stored.
TEST_F(BadInputTest, OusterPacketBagsAreProcessedAndBadMetadataIsNamed) {
  TestBagOptions o;
  o.ouster_metadata = kTestOusterMetadata;
  const v1::Job good = UploadAndWait("packets", MakeBag("packets.bag", o));
  EXPECT_EQ(good.state(), v1::JOB_STATE_SUCCEEDED) << good.error().message();

  o.ouster_metadata = "{\"lidar_mode\": \"16x10\", \"beam_altitude_angles\": [1, 2]";
  const v1::Job job = UploadAndWait("bad-metadata", MakeBag("bad-metadata.bag", o));
  EXPECT_EQ(job.state(), v1::JOB_STATE_FAILED);
  EXPECT_TRUE(Mentions(job.error().message(), "/ouster/metadata")) << job.error().message();
  EXPECT_TRUE(Mentions(job.error().message(), "not a JSON object")) << job.error().message();
  ExpectSessionFailedEmpty(job);
  ExpectStillHealthy();
}

}  // namespace
}  // namespace orchard::integration
