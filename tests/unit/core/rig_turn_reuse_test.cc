#include "server/jobs/rig_turn_reuse.h"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "Eigen/Geometry"
#include "server/store/sqlite_store.h"
#include "tests/unit/store/temp_dir.h"

namespace orchard::jobs {
namespace {

geometry::Pose Stated(double yaw_deg, double x_m = 0.1) {
  geometry::Pose p = geometry::Pose::Identity();
  p.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180.0, Eigen::Vector3d::UnitZ()).matrix();
  p.translation() = Eigen::Vector3d(x_m, -0.05, 0.2);
  return p;
}

RigTurnRecord Record(const geometry::Pose& stated, const Eigen::Vector3d& turn,
                     const std::string& check) {
  RigTurnRecord r;
  r.stated_body_from_camera = stated;
  r.turn_deg = turn;
  r.turn_from = turn.norm() > 0 ? "extrinsic check" : "none";
  r.check = check;
  return r;
}

TEST(RigTurnRecordTest, RoundTripsThroughTheJobResult) {
  RigTurnRecord r = Record(Stated(91.0), {0.35, -0.2, 0.05}, "consistent");
  r.shift_m = {0.012, -0.004, 0.0};
  const nlohmann::json result = {{"fruit_count", 3}, {"rig_extrinsic", RigTurnJson(r)}};
  const std::optional<RigTurnRecord> back = ParseRigTurn(nlohmann::json::parse(result.dump()));
  ASSERT_TRUE(back);
  EXPECT_TRUE(SameStatedExtrinsic(back->stated_body_from_camera, r.stated_body_from_camera));
  EXPECT_NEAR((back->turn_deg - r.turn_deg).norm(), 0.0, 1e-12);
  EXPECT_NEAR((back->shift_m - r.shift_m).norm(), 0.0, 1e-12);
  EXPECT_NEAR((MoveOf(*back) - MoveOf(r)).norm(), 0.0, 1e-12);
  EXPECT_EQ(back->turn_from, "extrinsic check");
  EXPECT_EQ(back->check, "consistent");
}

TEST(RigTurnRecordTest, RejectsMissingOrMalformedRecords) {
  EXPECT_FALSE(ParseRigTurn(nlohmann::json::object()));
  EXPECT_FALSE(ParseRigTurn(nlohmann::json::array()));
  nlohmann::json j = {{"rig_extrinsic", RigTurnJson(Record(Stated(0), {0.1, 0, 0}, "consistent"))}};
  nlohmann::json no_shift = j;  // a record of the first version: no shift
  no_shift["rig_extrinsic"].erase("camera_shift_m");
  ASSERT_TRUE(ParseRigTurn(no_shift));
  EXPECT_EQ(ParseRigTurn(no_shift)->shift_m.norm(), 0.0);
  nlohmann::json far_shift = j;
  far_shift["rig_extrinsic"]["camera_shift_m"] = {0.5, 0.0, 0.0};  // past rig's +-0.2 m
  EXPECT_FALSE(ParseRigTurn(far_shift));
  nlohmann::json no_check = j;
  no_check["rig_extrinsic"].erase("check");
  EXPECT_FALSE(ParseRigTurn(no_check));
  nlohmann::json short_turn = j;
  short_turn["rig_extrinsic"]["camera_turn_deg"] = {0.1, 0.2};
  EXPECT_FALSE(ParseRigTurn(short_turn));
  nlohmann::json huge_turn = j;
  huge_turn["rig_extrinsic"]["camera_turn_deg"] = {9.0, 0.0, 0.0};  // past rig's +-5 deg
  EXPECT_FALSE(ParseRigTurn(huge_turn));
  nlohmann::json text = j;
  text["rig_extrinsic"]["stated_body_from_camera"]["translation_m"] = "0 0 0";
  EXPECT_FALSE(ParseRigTurn(text));
}

TEST(RigTurnRecordTest, SameStatedExtrinsicWithinAMillimetreAndAHundredthOfADegree) {
  EXPECT_TRUE(SameStatedExtrinsic(Stated(90.0), Stated(90.005, 0.1005)));
  EXPECT_FALSE(SameStatedExtrinsic(Stated(90.0), Stated(90.02)));
  EXPECT_FALSE(SameStatedExtrinsic(Stated(90.0), Stated(90.0, 0.102)));
}

TEST(RigTurnRecordTest, CheckVerdicts) {
  EXPECT_EQ(CheckVerdict(std::nullopt), "off");
  fusion::ExtrinsicCheckResult r;
  EXPECT_EQ(CheckVerdict(r), "not judged");
  r.checked = true;
  EXPECT_EQ(CheckVerdict(r), "consistent");
  r.inconsistent = true;
  EXPECT_EQ(CheckVerdict(r), "inconsistent");
}

class RigTurnDonorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    auto s = store::SqliteStore::Open(dir_.File("orchard.db"));
    ASSERT_TRUE(s.ok()) << s.status();
    store_ = std::move(*s);
    farm_ = store_->CreateOrchard("farm")->id;
    other_ = store_->CreateOrchard("other")->id;
  }

  // A session of `orchard` whose localize job ends in `state` with `rig` in its result.
  int64_t FinishedJob(int64_t orchard, store::JobState state, std::optional<RigTurnRecord> rig) {
    const std::string sha = std::string(60, 'b') + std::to_string(1000 + next_++);
    store::UploadRecord u;
    u.orchard_id = orchard;
    u.file_name = "a.bag";
    u.size_bytes = 10;
    u.sha256 = sha;
    auto up = store_->CreateUpload(u);
    EXPECT_TRUE(up.ok());
    auto bag = store_->CompleteUpload(up->id, {0, sha, 10, "bags/" + sha, ""});
    EXPECT_TRUE(bag.ok()) << bag.status();
    auto s = store_->CreateSessionWithJob(orchard, "2024-06-" + std::to_string(10 + next_), "R1",
                                          {{*bag->bag_id, "a.bag"}}, "{}");
    EXPECT_TRUE(s.ok()) << s.status();
    const int64_t job = s->second.id;
    auto claimed = store_->ClaimNextJob("me", store::NowMs() + 10000);
    EXPECT_TRUE(claimed.ok() && *claimed && (*claimed)->id == job);
    nlohmann::json result = {{"pipeline", "localize"}};
    if (rig) result["rig_extrinsic"] = RigTurnJson(*rig);
    EXPECT_TRUE(store_->FinishJob(job, state, 0, "", result.dump()).ok());
    std::this_thread::sleep_for(std::chrono::milliseconds(3));  // distinct end times
    return job;
  }

  testing::TempDir dir_;
  std::unique_ptr<store::SqliteStore> store_;
  int64_t farm_ = 0, other_ = 0;
  int next_ = 0;
};

TEST_F(RigTurnDonorTest, ConfirmedTurnsOfTheOrchardLatestFirst) {
  const int64_t a = FinishedJob(farm_, store::JobState::kSucceeded,
                                Record(Stated(90), {0.3, 0.3, 0}, "consistent"));
  FinishedJob(farm_, store::JobState::kSucceeded, Record(Stated(90), {0.9, 0, 0}, "not judged"));
  FinishedJob(farm_, store::JobState::kSucceeded, Record(Stated(90), {0.8, 0, 0}, "inconsistent"));
  FinishedJob(farm_, store::JobState::kFailed, Record(Stated(90), {0.7, 0, 0}, "consistent"));
  FinishedJob(farm_, store::JobState::kSucceeded, std::nullopt);  // before the record existed
  FinishedJob(other_, store::JobState::kSucceeded, Record(Stated(90), {0.6, 0, 0}, "consistent"));
  const int64_t b = FinishedJob(farm_, store::JobState::kSucceeded,
                                Record(Stated(45), {0, 0.4, 0}, "consistent"));

  auto donors = FindRigTurnDonors(*store_, farm_, /*exclude_job=*/0);
  ASSERT_TRUE(donors.ok()) << donors.status();
  ASSERT_EQ(donors->size(), 2u);
  EXPECT_EQ((*donors)[0].job_id, b);
  EXPECT_EQ((*donors)[1].job_id, a);
  EXPECT_NEAR((*donors)[1].record.turn_deg.x(), 0.3, 1e-12);

  // The latest donor with this session's stated extrinsic, not the latest donor.
  const RigTurnDonor* m = MatchingDonor(*donors, Stated(90));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->job_id, a);
  EXPECT_EQ(MatchingDonor(*donors, Stated(10)), nullptr);

  auto without_b = FindRigTurnDonors(*store_, farm_, b);
  ASSERT_TRUE(without_b.ok());
  ASSERT_EQ(without_b->size(), 1u);
  EXPECT_EQ((*without_b)[0].job_id, a);
}

TEST_F(RigTurnDonorTest, AConfirmedZeroTurnIsADonorToo) {
  FinishedJob(farm_, store::JobState::kSucceeded, Record(Stated(90), {0.3, 0.3, 0}, "consistent"));
  const int64_t fixed =
      FinishedJob(farm_, store::JobState::kSucceeded, Record(Stated(90), {0, 0, 0}, "consistent"));
  auto donors = FindRigTurnDonors(*store_, farm_, 0);
  ASSERT_TRUE(donors.ok());
  ASSERT_EQ(donors->size(), 2u);
  const RigTurnDonor* m = MatchingDonor(*donors, Stated(90));
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(m->job_id, fixed);  // the rig was re-calibrated since: nothing to reuse
  EXPECT_EQ(m->record.turn_deg.norm(), 0.0);
}

TEST_F(RigTurnDonorTest, PagesThroughManyJobs) {
  int64_t last = 0;
  for (int i = 0; i < 7; ++i) {
    last = FinishedJob(farm_, store::JobState::kSucceeded,
                       Record(Stated(90), {0.1 * i, 0, 0}, "consistent"));
  }
  auto donors = FindRigTurnDonors(*store_, farm_, 0, /*page_size=*/3);
  ASSERT_TRUE(donors.ok());
  ASSERT_EQ(donors->size(), 7u);
  EXPECT_EQ((*donors)[0].job_id, last);
}

}  // namespace
}  // namespace orchard::jobs
